"""The geometrically nonlinear modal reduced-order model of a clamped wing (seed paper Eq. 2-5).

    M q'' + E1 q + E2 m2(q) + E3 m3(q) = F(q)

q (n,) are the amplitudes of the ROM basis (truncated linear modes plus spanwise foreshortening
modes, :mod:`simulator.rom.basis`).  The physical displacement is recovered as

    u(q) = Phi q + X2 m2(q) + X3 m3(q)

for the translations, where the optional nonlinear expansion X2, X3 (implicit condensation and
expansion style, fitted on the part of the FE translations outside the basis) carries what the
basis cannot, e.g. the foreshortening shapes beyond the spanwise modes.  It is M-orthogonal
to Phi, so projecting a recovered field returns q.

Nodal rotations: the rotational rows theta = Phi_r q are linear rotation vectors.  With
``span_axis`` given, they are mapped to finite rotations by the inextensible-beam relation
(:func:`simulator.rom.rotations.inextensible_rotation`: bending angle asin|theta_perp|, twist
theta . t0 about the deformed axis), because for a strongly bent beam the recovered slope is
sin(angle), not the angle -- a linear map underestimates the tip rotation by ~8 % at 40 % span
tip deflection, and with it the direction of the follower loads.  Without ``span_axis``,
R = exp(theta).  The modal load of nodal
forces f (n_nodes, 6) is F = Phi^T f; follower loads depend on q through the recovered nodal
rotations (:func:`follower_modal_load`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .envelope import EnvelopePolicy, check_envelope
from .polynomial import ModalPolynomial, monomial_tables, monomials, unique_to_full
from .rotations import inextensible_rotation, rotation_matrix, rotation_vector, state_coordinates

ROM_VERSION = "flexwing-rom-2"


class RomNonConvergenceError(RuntimeError):
    """The ROM Newton iteration failed; the message names the load increment and load factor."""


@dataclass(frozen=True)
class RomMetadata:
    """Where a ROM came from and how well it was identified.

    model_hash        : hash of the structural model it was identified from (see io.model_hash)
    settings          : identification settings as a JSON string
    fit_residual      : relative residual of the regression (Eq. 6), ||A X - B|| / ||B||
    condition_number  : condition number of the scaled regression matrix
    version           : ROM_VERSION of the code that built it
    labels            : names of the basis vectors ("flap1", "torsion1", "span1", ...)
    conservative      : E2, E3 are the derivatives of a strain-energy polynomial
                        (:mod:`simulator.rom.energy`): symmetric tangent, path-independent work,
                        :meth:`NonlinearROM.strain_energy` defined; False for the regression ROM
                        of Eq. 6, whose fitted force is not a gradient
    """

    model_hash: str = ""
    settings: str = "{}"
    fit_residual: float = float("nan")
    condition_number: float = float("nan")
    version: str = ROM_VERSION
    labels: tuple[str, ...] = ()
    conservative: bool = False

    def settings_dict(self) -> dict:
        return json.loads(self.settings)


@dataclass(frozen=True)
class RomStaticSolution:
    """Converged ROM static state.

    q            : (n,)  modal coordinates at the full load
    load_factors : (s,)  load factor of each converged increment
    q_path       : (s, n) modal coordinates after each increment
    iterations   : total Newton iterations (linear solves)
    residual     : final ||F_int - F_ext|| (generalised force)
    newton_solves: Newton solves, i.e. increments attempted (converged or cut)
    """

    q: np.ndarray
    load_factors: np.ndarray
    q_path: np.ndarray
    iterations: int
    residual: float
    newton_solves: int = 0


LoadFunction = Callable[[np.ndarray], "np.ndarray | tuple[np.ndarray, np.ndarray]"]


@dataclass(frozen=True)
class NonlinearROM:
    """Cubic modal ROM of a clamped beam-stick component.

    basis            : (n_dof, n)      ROM basis in full DOFs (6 per node, global frame,
                                       node-major; rotations as rotation vectors), 0 on fixed DOFs
    projector        : (n, n_dof)      (Phi^T M Phi)^-1 Phi^T M: u -> q
    mass             : (n, n)          modal mass Phi^T M Phi [kg m^2-scaled by the normalisation]
    E1               : (n, n)          linear modal stiffness Phi^T K Phi
    E2               : (n, n_quad)     quadratic coefficients, monomials ``quad_index``
    E3               : (n, n_cubic)    cubic coefficients, monomials ``cubic_index``
    quad_index       : (n_quad, 2) int (j, l), j <= l
    cubic_index      : (n_cubic, 3) int (j, l, p), j <= l <= p
    fixed_dofs       : (k,) int        constrained DOFs of the FE model (clamped root)
    node_coordinates : (n_nodes, 3) m  undeformed node positions
    metadata         : RomMetadata
    expansion2       : (n_dof, n_quad) or None   quadratic displacement expansion X2 [m, rad]
    expansion3       : (n_dof, n_cubic) or None  cubic displacement expansion X3
    span_axis        : (n_nodes, 3) or None      undeformed unit span axis per node: finite
                                                 rotations by the inextensible map (else exp)
    envelope         : (2, n) or None            [lower; upper] of each coordinate over the
                                                 training states (:mod:`simulator.rom.envelope`)
    """

    basis: np.ndarray
    projector: np.ndarray
    mass: np.ndarray
    E1: np.ndarray
    E2: np.ndarray
    E3: np.ndarray
    quad_index: np.ndarray
    cubic_index: np.ndarray
    fixed_dofs: np.ndarray
    node_coordinates: np.ndarray
    metadata: RomMetadata = field(default_factory=RomMetadata)
    expansion2: np.ndarray | None = None
    expansion3: np.ndarray | None = None
    span_axis: np.ndarray | None = None
    envelope: np.ndarray | None = None
    _poly: ModalPolynomial = field(init=False, repr=False, compare=False)
    _kin: ModalPolynomial = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = self.basis.shape[1]
        t = monomial_tables(n)
        if not (np.array_equal(self.quad_index, t.quad) and np.array_equal(self.cubic_index, t.cubic)):
            raise ValueError("monomial index tables do not match the canonical ordering")
        if self.basis.shape[0] != 6 * self.node_coordinates.shape[0]:
            raise ValueError("basis rows must be 6 per node")
        object.__setattr__(self, "_poly", ModalPolynomial(self.E1, self.E2, self.E3))
        if self.metadata.conservative:
            asymmetry = potential_asymmetry(self.E1, self.E2, self.E3)
            if asymmetry > 1e-9:
                raise ValueError(
                    "NonlinearROM: metadata says conservative, but E1, E2, E3 are not the "
                    f"derivatives of a strain energy (relative asymmetry {asymmetry:.2e} > 1e-9)")
        n_dof = self.basis.shape[0]
        if self.expansion2 is None:
            object.__setattr__(self, "expansion2", np.zeros((n_dof, t.n_quad)))
        if self.expansion3 is None:
            object.__setattr__(self, "expansion3", np.zeros((n_dof, t.n_cubic)))
        object.__setattr__(self, "_kin", ModalPolynomial(self.basis, self.expansion2, self.expansion3))

    @staticmethod
    def build(
        basis: np.ndarray,
        projector: np.ndarray,
        mass: np.ndarray,
        E1: np.ndarray,
        E2: np.ndarray,
        E3: np.ndarray,
        fixed_dofs: np.ndarray,
        node_coordinates: np.ndarray,
        metadata: RomMetadata | None = None,
        expansion2: np.ndarray | None = None,
        expansion3: np.ndarray | None = None,
        span_axis: np.ndarray | None = None,
        envelope: np.ndarray | None = None,
    ) -> "NonlinearROM":
        """Construct with the canonical monomial tables."""
        t = monomial_tables(basis.shape[1])
        opt = lambda a: None if a is None else np.asarray(a, float)  # noqa: E731
        return NonlinearROM(
            np.asarray(basis, float), np.asarray(projector, float), np.asarray(mass, float),
            np.asarray(E1, float), np.asarray(E2, float), np.asarray(E3, float),
            np.array(t.quad), np.array(t.cubic), np.asarray(fixed_dofs, int),
            np.asarray(node_coordinates, float), metadata or RomMetadata(),
            opt(expansion2), opt(expansion3), opt(span_axis), opt(envelope),
        )

    @property
    def kinematics(self) -> ModalPolynomial:
        """The displacement map q -> u(q) (n_dof outputs) with its Jacobian."""
        return self._kin

    @property
    def has_expansion(self) -> bool:
        return bool(np.any(self.expansion2) or np.any(self.expansion3))

    # ---- sizes -------------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return int(self.basis.shape[1])

    @property
    def n_nodes(self) -> int:
        return int(self.node_coordinates.shape[0])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.metadata.labels

    @property
    def polynomial(self) -> ModalPolynomial:
        return self._poly

    @property
    def is_conservative(self) -> bool:
        """Whether the internal force is the gradient of :meth:`strain_energy` (checked on
        construction: the full tensors of E2, E3 are symmetric in all their indices)."""
        return bool(self.metadata.conservative)

    # ---- modal forces ------------------------------------------------------------------------
    def strain_energy(self, q: np.ndarray) -> float:
        """Modal strain energy U(q) [J] of a conservative ROM, U(0) = 0, with dU/dq = internal_force.

        U = 1/2 q^T E1 q + 1/3 q^T E2 m2(q) + 1/4 q^T E3 m3(q): the cubic and quartic parts of
        the energy are homogeneous, so q . grad U_d = d U_d (Euler), and the integral of the
        force along the ray from 0 to q is U.  ValueError for a non-conservative ROM, whose
        force has no potential (its work depends on the path)."""
        if not self.is_conservative:
            raise ValueError(
                "strain_energy: this ROM is not conservative (its E2, E3 come from the regression "
                "of Eq. 6 and are not the gradient of an energy); identify it with "
                "IdentificationSettings(conservative=True)")
        q = np.asarray(q, float).reshape(self.n_modes)
        m2, m3 = monomials(q)
        return float(0.5 * q @ self.E1 @ q + q @ (self.E2 @ m2) / 3.0 + q @ (self.E3 @ m3) / 4.0)

    def internal_force(self, q: np.ndarray) -> np.ndarray:
        """E1 q + E2 m2 + E3 m3, q (n,) -> (n,)."""
        return self._poly.force(q)

    def tangent(self, q: np.ndarray) -> np.ndarray:
        """Tangent stiffness dF_int/dq (n, n), including the nonlinear part."""
        return self._poly.tangent(q)

    def force_and_tangent(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._poly.force_and_tangent(q)

    def modal_load(self, nodal: np.ndarray) -> np.ndarray:
        """Phi^T f for nodal forces/moments f (n_nodes, 6) in the global frame -> (n,)."""
        return self.basis.T @ np.asarray(nodal, float).reshape(-1)

    # ---- kinematics --------------------------------------------------------------------------
    def recover(self, q: np.ndarray, *, linear: bool = False) -> np.ndarray:
        """Physical displacement (n_nodes, 6): translations [m] and rotation vectors [rad].

        Translations Phi_t q + X2 m2 + X3 m3, rotation vectors log R(q) (see :meth:`rotations`).
        ``linear=True`` returns Phi q (the coordinates the projection works with)."""
        q = np.asarray(q, float)
        if linear:
            return (self.basis @ q).reshape(self.n_nodes, 6)
        u = self._kin.force(q).reshape(self.n_nodes, 6)
        if self.span_axis is not None:
            u[:, 3:] = rotation_vector(inextensible_rotation(u[:, 3:], self.span_axis))
        return u

    def rotations(self, q: np.ndarray) -> np.ndarray:
        """Nodal rotation matrices (n_nodes, 3, 3) of the state q."""
        theta = self._kin.force(np.asarray(q, float)).reshape(self.n_nodes, 6)[:, 3:]
        if self.span_axis is not None:
            return inextensible_rotation(theta, self.span_axis)
        return rotation_matrix(theta)

    def state_coordinates(self, translation: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """Displacement coordinates (n_nodes, 6) of a physical state for the projection
        (:func:`simulator.rom.rotations.state_coordinates` with this ROM's span axes)."""
        return state_coordinates(translation, rotation, self.span_axis)

    def project_state(self, translation: np.ndarray, rotation: np.ndarray) -> np.ndarray:
        """Modal coordinates of a physical (e.g. FE) state: project(state_coordinates(...))."""
        return self.project(self.state_coordinates(translation, rotation))

    def project(self, displacement: np.ndarray) -> np.ndarray:
        """Modal coordinates of a full displacement (n_nodes, 6) or (n_dof,) (or a batch (k, n_dof))."""
        u = np.asarray(displacement, float)
        if u.ndim == 2 and u.shape == (self.n_nodes, 6):
            u = u.reshape(-1)
        return u @ self.projector.T

    # ---- statics -----------------------------------------------------------------------------
    def solve_static(
        self,
        load: np.ndarray | LoadFunction,
        *,
        q0: np.ndarray | None = None,
        n_increments: int = 4,
        tol: float = 1e-9,
        max_iter: int = 25,
        max_bisections: int = 6,
        max_newton_solves: int = 100,
        envelope: EnvelopePolicy = EnvelopePolicy.WARN,
    ) -> RomStaticSolution:
        """Newton-Raphson on E1 q + f_nl(q) = lam F with the load factor lam raised from 0 to 1.

        load : (n,) constant modal load, or a callable q -> F (n,) or (F, dF/dq (n, n)) for
               configuration-dependent (follower) loads; without a Jacobian it is differenced.
        tol  : convergence on ||R|| <= tol * max(||F||, ||E1|| * 1e-12), F the full (lam = 1) load
               at the iterate, so that every increment, however far it was cut, is converged to
               the same absolute accuracy; or ||R|| at the rounding floor of its terms.
        Increments start at 1 / n_increments; a failing one is halved, down to
        1 / (n_increments 2^max_bisections); after an increment that converged at the size
        it was first tried at, the next is doubled (up to the nominal size), so the steps
        recover after cuts instead of ratcheting down.

        RomNonConvergenceError names the increment, its load factors and the Newton solves
        spent (attributes ``increment``, ``load_factor`` (last converged), ``attempted_load_factor``,
        ``newton_solves``, ``iterations``, ``residual``), raised when an increment fails at the
        smallest size, when ``max_newton_solves`` Newton solves (increment attempts) have not
        reached lam = 1, or when the number of real negative eigenvalues of the tangent
        T(q) - lam dF/dq differs from the start's even at the smallest increment: the path
        crossed a limit or bifurcation point, and what lies beyond is no stable continuation of it
        (the increments would creep towards the limit point, or Newton jump to a far, unstable
        branch of the polynomial).  The count, not the determinant's sign, since near a limit
        point Newton can land on a branch with two negative eigenvalues.

        envelope : a converged state with a coordinate outside the training envelope (an
               extrapolation of the identified stiffness) warns (RomEnvelopeWarning, default),
               raises (RomEnvelopeError) or is ignored; the message names the coordinates and
               how far out they are (:mod:`simulator.rom.envelope`).
        """
        n = self.n_modes
        if callable(load):
            load_fn = _with_jacobian(load)
        else:
            F_const = np.asarray(load, float).reshape(n)
            zero = np.zeros((n, n))
            load_fn = lambda q: (F_const, zero)  # noqa: E731
        q = np.zeros(n) if q0 is None else np.asarray(q0, float).copy()
        nominal = 1.0 / max(1, n_increments)
        smallest = nominal / 2.0**max_bisections
        inertia0 = _inertia(self._poly.tangent(q))
        # |E1| |q| + |E2| |m2| + |E3| |m3|: the sum of the magnitudes of the internal-force terms
        magnitudes = ModalPolynomial(np.abs(self.E1), np.abs(self.E2), np.abs(self.E3))
        lam, dlam = 0.0, nominal
        lams, path = [], []
        solves = total_it = 0
        res = 0.0
        cut = False  # whether the current increment was halved

        def failure(what: str, target: float) -> RomNonConvergenceError:
            err = RomNonConvergenceError(
                f"ROM static solve: increment {len(lams) + 1} (load factor {lam:.4g} -> "
                f"{target:.4g}) {what}; {solves} Newton solves, {total_it} iterations, residual "
                f"{res:.3e}")
            err.increment, err.load_factor, err.attempted_load_factor = len(lams) + 1, lam, target
            err.newton_solves, err.iterations, err.residual = solves, total_it, res
            return err

        while lam < 1.0 - 1e-14:
            target = min(1.0, lam + dlam)
            if solves >= max_newton_solves:
                raise failure(f"not reached within max_newton_solves={max_newton_solves}", target)
            q_try, ok, it, res, tangent = self._newton(load_fn, q, target, tol, max_iter, magnitudes)
            solves += 1
            total_it += it
            if not ok:
                if dlam <= smallest * (1.0 + 1e-9):
                    raise failure(f"did not converge in {max_iter} Newton iterations at the "
                                  f"smallest increment ({max_bisections} bisections)", target)
                dlam /= 2.0
                cut = True
                continue
            if _inertia(tangent) != inertia0:
                # a limit or bifurcation point between lam and target, or Newton's jump to a far
                # branch from too long an increment: a shorter one tells them apart
                if dlam > smallest * (1.0 + 1e-9):
                    dlam /= 2.0
                    cut = True
                    continue
                raise failure("crossed a limit or bifurcation point: a real eigenvalue of the "
                              "tangent stiffness changed sign within the smallest increment", target)
            q, lam = q_try, target
            lams.append(lam)
            path.append(q.copy())
            if not cut:
                dlam = min(2.0 * dlam, nominal)
            cut = False
        check_envelope(self.envelope, self.labels, q, envelope, "ROM static solution")
        return RomStaticSolution(q, np.array(lams), np.array(path).reshape(-1, n), total_it, res,
                                 solves)

    def _newton(self, load_fn, q, lam, tol, max_iter, magnitudes):
        """Newton iterations at load factor lam from q: (q, converged, iterations, residual,
        tangent T - lam dF/dq at q).  ``magnitudes`` evaluates the summed term magnitudes for
        the rounding floor (:meth:`solve_static`)."""
        floor = 1e-12 * max(float(np.abs(np.diag(self.E1)).max()), 1e-300)
        # line-search merit in displacement-like units: the spanwise equations are orders of
        # magnitude stiffer than the bending ones and would dominate a plain residual norm
        dinv = 1.0 / np.maximum(np.abs(np.diag(self.E1)), floor)
        # rounding of a sum of k terms: k eps sum|terms| (k = terms per row of the polynomial)
        gamma = (self.n_modes + self.E2.shape[1] + self.E3.shape[1] + 1) * float(np.finfo(float).eps)
        q = q.copy()
        res = np.inf
        T = None
        for it in range(max_iter + 1):
            Fi, Ti = self._poly.force_and_tangent(q)
            Fe, Je = load_fn(q)
            R = Fi - lam * Fe
            res = float(np.linalg.norm(R))
            T = Ti - lam * Je
            rounding = gamma * float(np.linalg.norm(magnitudes.force(np.abs(q)) + np.abs(lam * Fe)))
            if res <= tol * max(float(np.linalg.norm(Fe)), floor) or res <= rounding:
                return q, True, it, res, T
            if it == max_iter:
                break
            try:
                dq = -np.linalg.solve(T, R)
            except np.linalg.LinAlgError:
                return q, False, it, res, T
            if not np.all(np.isfinite(dq)):
                return q, False, it, res, T
            # backtracking (the polynomial can overshoot far from the identification data):
            # the first of steps 1, 1/2, 1/4, 1/8 that lowers the merit, else the full step
            merit0 = np.linalg.norm(dinv * R)
            step = 1.0
            value = getattr(load_fn, "value", None) or (lambda x: load_fn(x)[0])
            for _ in range(4):
                r_new = self._poly.force(q + step * dq) - lam * value(q + step * dq)
                if np.all(np.isfinite(r_new)) and np.linalg.norm(dinv * r_new) < merit0:
                    break
                step *= 0.5
            else:
                step = 1.0
            q = q + step * dq
        return q, False, max_iter, res, T

    # ---- linearisation -----------------------------------------------------------------------
    def tangent_frequencies(
        self, q: np.ndarray, load: LoadFunction | None = None, n: int | None = None
    ) -> np.ndarray:
        """Natural frequencies [Hz] of the ROM linearised about q: eig(T(q) - dF_ext/dq, M).

        With ``load`` the load stiffness of configuration-dependent loads is included
        (nonsymmetric in general; real parts of the eigenvalues are used).
        """
        T = self.tangent(q)
        if load is not None:
            T = T - _with_jacobian(load)(q)[1]
        lam = np.linalg.eigvals(np.linalg.solve(self.mass, T))
        lam = np.sort(lam.real)
        f = np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
        return f if n is None else f[:n]


def _inertia(T: np.ndarray) -> int:
    """Number of real negative eigenvalues of the tangent ``T`` (n, n): a refinement of the
    determinant's sign (its parity), blind like it to complex pairs, which a non-symmetric
    tangent (follower loads) may have and which are no static instability."""
    ev = np.linalg.eigvals(T)
    real = np.abs(ev.imag) <= 1e-9 * max(float(np.abs(ev).max()), 1e-300)
    return int((real & (ev.real < 0.0)).sum())


def potential_asymmetry(E1: np.ndarray, E2: np.ndarray, E3: np.ndarray) -> float:
    """How far the force E1 q + E2 m2 + E3 m3 is from the gradient of a potential: the largest
    of |E1 - E1^T| / |E1|, and the same for the full tensors E2_ijl - E2_jil, E3_ijlp - E3_jilp
    relative to their norms (all zero, to rounding, for a force derived from an energy)."""
    E2f, E3f = unique_to_full(np.asarray(E2, float), np.asarray(E3, float))
    out = 0.0
    for full, swapped in ((np.asarray(E1, float), np.asarray(E1, float).T),
                          (E2f, np.swapaxes(E2f, 0, 1)), (E3f, np.swapaxes(E3f, 0, 1))):
        scale = float(np.linalg.norm(full))
        if scale > 0:
            out = max(out, float(np.linalg.norm(full - swapped)) / scale)
    return out


def _with_jacobian(load: LoadFunction) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    def fn(q):
        out = load(q)
        if isinstance(out, tuple):
            return np.asarray(out[0], float), np.asarray(out[1], float)
        F = np.asarray(out, float)
        n = q.size
        J = np.empty((F.size, n))
        h = 1e-7 * max(1.0, float(np.abs(q).max()))
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            J[:, k] = (np.asarray(load(q + dq), float) - np.asarray(load(q - dq), float)) / (2 * h)
        return F, J

    if hasattr(load, "value"):
        fn.value = load.value
    return fn


# the modal loads live in loads.py; re-exported here, where they were first defined
from .loads import conjugate_modal_load, follower_modal_load, node_kinematics  # noqa: E402,F401
