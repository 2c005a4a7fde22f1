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
from .rotations import (
    inextensible_rotation,
    rotation_matrix,
    rotation_vector,
    skew,
    state_coordinates,
    tangent_operator,
)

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
        reached lam = 1, or when the determinant of the tangent T(q) - lam dF/dq changes sign from
        the start: the path crossed a limit or bifurcation point, and what lies beyond is no
        stable continuation of it (the increments would creep towards the limit point, or Newton
        jump to a far, unstable branch of the polynomial).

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
        sign0 = np.linalg.slogdet(self._poly.tangent(q))[0]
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
            if np.linalg.slogdet(tangent)[0] != sign0:
                raise failure("crossed a limit or bifurcation point: the determinant of the "
                              "tangent stiffness changed sign", target)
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


def follower_modal_load(
    rom: NonlinearROM,
    follower: np.ndarray | None = None,
    dead: np.ndarray | None = None,
) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Modal load of nodal follower and dead loads, with its analytic Jacobian.

    follower : (n_nodes, 6)  forces [N] and moments [N m] in the undeformed global frame; at a
               deformed state each node's pair is rotated by the node's rotation R_i(q)
               (:meth:`NonlinearROM.rotations`, the same convention as the FE statics)
    dead     : (n_nodes, 6)  fixed-direction loads, global frame
    Returns q -> (F (n,), dF/dq (n, n)) with F = Phi^T [R f_follower + f_dead], or J(q)^T [...]
    with J = Phi + dX/dq for a ROM with a nonlinear displacement expansion X (the virtual work
    of the loads through the displacement map of the ROM).  For a conservative ROM the loads'
    virtual work is taken through its kinematics exactly: :func:`conjugate_modal_load`.
    """
    if rom.is_conservative:
        return conjugate_modal_load(rom, follower, dead)
    nn = rom.n_nodes
    Phi = rom.basis
    Phi_blocks = Phi.reshape(nn, 6, -1)  # (nn, 6, n)
    dead_full = np.zeros(6 * nn) if dead is None else np.asarray(dead, float).reshape(-1)
    F_dead = Phi.T @ dead_full
    # with a nonlinear expansion u(q) = Phi q + X2 m2 + X3 m3 the loads work through its
    # Jacobian J(q) = Phi + dX/dq: F = J^T f, e.g. a follower lift tilted inboard by the bending
    # slope does work on the foreshortening carried by X
    xmap = (ModalPolynomial(np.zeros_like(Phi), rom.expansion2, rom.expansion3)
            if rom.has_expansion else None)
    if follower is None:
        zero = np.zeros((rom.n_modes, rom.n_modes))
        if xmap is None:
            return lambda q: (F_dead, zero)
        return lambda q: tuple(a + b for a, b in zip((F_dead, zero), xmap.transpose_product(q, dead_full)))
    f0 = np.asarray(follower, float).reshape(nn, 2, 3)
    active = np.flatnonzero(np.abs(f0).sum(axis=(1, 2)) > 0)
    f0a = f0[active]
    na = len(active)
    Pflat = Phi_blocks[active].reshape(na * 6, -1)  # (6 na, n) force / moment rows of Phi
    act_rows = (6 * active[:, None] + np.arange(6)[None, :]).ravel()
    rot_rows = (6 * active[:, None] + np.arange(3, 6)[None, :]).ravel()
    theta_map = rom.kinematics.rows(rot_rows)  # rotation vectors of the loaded nodes
    axis = None if rom.span_axis is None else rom.span_axis[active]

    def rotated(q, jacobian):
        th, dth = theta_map.force_and_tangent(np.asarray(q, float))
        theta = th.reshape(na, 3)
        if axis is None:
            R = rotation_matrix(theta)
            T = tangent_operator(theta) if jacobian else None
        else:
            R, T = inextensible_rotation(theta, axis, jacobian=True) if jacobian else (
                inextensible_rotation(theta, axis), None)
        fr = np.einsum("aij,akj->aki", R, f0a)  # (na, 2, 3) rotated force and moment
        return fr, T, dth

    def full_load(fr):
        f = dead_full.copy()
        f[act_rows] += fr.reshape(-1)
        return f

    def value(q):
        fr, _, _ = rotated(q, False)
        F = F_dead + Pflat.T @ fr.reshape(-1)
        return F if xmap is None else F + xmap.transpose_product(q, full_load(fr))[0]

    def fn(q):
        fr, T, dth = rotated(q, True)
        F = F_dead + Pflat.T @ fr.reshape(-1)
        # d(R f) = -[R f]x T dtheta (T: spin per rotation-vector change), dtheta = (dtheta/dq) dq
        G = np.einsum("aij,ajn->ain", T, dth.reshape(na, 3, -1))  # spin per dq, (na, 3, n)
        dfr = -np.einsum("akij,ajn->akin", skew(fr), G).reshape(na * 6, -1)  # (6 na, n)
        J = Pflat.T @ dfr
        if xmap is not None:
            Fx, Jx = xmap.transpose_product(q, full_load(fr))
            F, J = F + Fx, J + Jx + xmap.tangent(q)[act_rows].T @ dfr
        return F, J

    fn.value = value
    return fn


def node_kinematics(t_map: ModalPolynomial, r_map: ModalPolynomial, axis: np.ndarray | None,
                    q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotations R (na, 3, 3), translation Jacobian J_t (3 na, n) and spin Jacobian G (na, 3, n)
    of na nodes at q, from the ROM's translation rows ``t_map`` and rotation rows ``r_map``
    (:attr:`NonlinearROM.kinematics` restricted to the nodes) and their span axes (None: exp)."""
    q = np.asarray(q, float)
    th, dth = r_map.force_and_tangent(q)
    theta = th.reshape(-1, 3)
    if axis is None:
        R, W = rotation_matrix(theta), tangent_operator(theta)
    else:
        R, W = inextensible_rotation(theta, axis, jacobian=True)
    G = np.einsum("aij,ajn->ain", W, dth.reshape(theta.shape[0], 3, -1))
    return R, t_map.tangent(q), G


def conjugate_modal_load(
    rom: NonlinearROM,
    follower: np.ndarray | None = None,
    dead: np.ndarray | None = None,
    step: float = 1e-7,
) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Generalised force conjugate to q of nodal follower and dead loads (see
    :func:`follower_modal_load` for the arguments), through the ROM's own kinematics:

        F(q) = sum_nodes  J_t(q)^T f_i(q) + G_i(q)^T m_i(q)

    J_t = d u_t / dq (the translation rows of Phi + dX/dq) and G_i = W_i d theta_i / dq the spatial
    spin of node i per dq (W of :func:`simulator.rom.rotations.inextensible_rotation`, or the
    exponential map's tangent), so that F . dq is the virtual work of the loads: a nodal moment
    works through the spin of the section, not through the rotation coordinates Phi_r q.  This
    is the load of the condensed strain energy (:mod:`simulator.rom.condensation`).  Returns
    q -> (F, dF/dq) with dF/dq by central differences (relative step ``step``)."""
    nn = rom.n_nodes
    fol = np.zeros((nn, 6)) if follower is None else np.asarray(follower, float).reshape(nn, 6)
    ded = np.zeros((nn, 6)) if dead is None else np.asarray(dead, float).reshape(nn, 6)
    active = np.flatnonzero(np.abs(fol).sum(axis=1) + np.abs(ded).sum(axis=1) > 0)
    na = len(active)
    kin = rom.kinematics
    t_rows = (6 * active[:, None] + np.arange(3)[None, :]).ravel()
    r_rows = (6 * active[:, None] + np.arange(3, 6)[None, :]).ravel()
    t_map, r_map = kin.rows(t_rows), kin.rows(r_rows)
    axis = None if rom.span_axis is None else rom.span_axis[active]
    f_fol = fol[active].reshape(na, 2, 3)
    f_ded = ded[active].reshape(na, 2, 3)

    def value(q):
        R, Jt, G = node_kinematics(t_map, r_map, axis, q)
        f = np.einsum("aij,akj->aki", R, f_fol) + f_ded  # (na, 2, 3) force and moment
        return Jt.T @ f[:, 0].reshape(-1) + np.einsum("ain,ai->n", G, f[:, 1])

    def fn(q):
        q = np.asarray(q, float)
        h = step * max(1.0, float(np.abs(q).max()))
        J = np.empty((q.size, q.size))
        for k in range(q.size):
            dq = np.zeros(q.size)
            dq[k] = h
            J[:, k] = (value(q + dq) - value(q - dq)) / (2 * h)
        return value(q), J

    fn.value = value
    return fn
