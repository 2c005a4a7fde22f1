"""Strain-energy (conservative) identification of the modal nonlinear stiffness (seed paper Eq. 2).

The internal force of the ROM is taken as the gradient of a modal strain-energy polynomial::

    U(q) = 1/2 q^T E1 q + sum_m a_m mu_m(q),      mu_m : monomials of degree 3 and 4
    F_i(q) = dU/dq_i = E1_ij q_j + E2_ijl q_j q_l + E3_ijlp q_j q_l q_p

so E2 and E3 follow from the energy coefficients a by differentiation: the full tensors E2_ijl and
E3_ijlp are symmetric in all their indices, the tangent d2U/dq2 is symmetric, and the work of the
internal force around any closed loop of states is zero.  Energy monomials are stored like the
force monomials of :mod:`simulator.rom.polynomial`: unique index tuples j <= l <= p (<= r),
lexicographic, cubic then quartic.

Identification (:func:`fit_strain_energy`): least squares of the gradient of U against the
nonlinear part of the modal forces of FE training states, B_k = F_k - E1 q_k, in the energy
norm: equation i is weighted by 1 / sqrt(E1_ii), each sample by the inverse energy norm of its
own modal load, so that moderate states count as much as the largest.  The data must be a
gradient: :mod:`simulator.rom.condensation` provides them (implicit condensation, dead loads
K Phi lambda; measured on the tapered test wing, seed 0, the weighted energy-fit residual is
2.8-3 % with them against 26 % with the follower test loads of the regression, whose states are
not a gradient in the ROM's coordinates).  The unknowns are n_cubic + n_quartic of the
coordinates that carry nonlinear terms instead of n (n_quad + n_cubic) for a general cubic
(1287 against 3872 for eleven bending/torsion coordinates).

The spanwise (foreshortening) coordinates are CONDENSED: U_c(q_b) = min of the FE strain energy
over the displacements with the bending/torsion coordinates q_b, which the condensation states
realise (the axial field relaxes freely in the FE), so the conservative ROM's basis has no
spanwise modes and the foreshortening is recovered by the nonlinear displacement expansion
u = Phi q + X2 m2 + X3 m3 (whose Jacobian carries the loads' work on it, e.g. of a follower lift
tilted inboard).  Measured alternatives on the tapered test wing (seed 0): spanwise coordinates
kept in the energy with free q_s q_j q_l terms, fit residual 0.91 (the large terms E1_ss q_s and
the membrane coupling must cancel to the bending forces' size); kept and measured from a fitted
foreshortening, 1/2 (q_s - h(q_b))^T E1_ss (q_s - h(q_b)) with h quadratic, bending-equation
residuals 0.5-7 (the quartic part of the foreshortening that a quadratic h misses, times E1_ss).
Static-correction coordinates with residual coupling (residual flexibility) stay linear, in
every equation including their own (no monomial contains them), as in the regression.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import scipy.linalg
import scipy.sparse

from .polynomial import _cubic_lookup, _quad_lookup, monomial_tables, monomials
from .regression import RegressionResult


def n_quartic(n: int) -> int:
    return n * (n + 1) * (n + 2) * (n + 3) // 24


@lru_cache(maxsize=32)
def quartic_table(n: int) -> np.ndarray:
    """(n_quartic, 4) int: the unique quartic monomials q_j q_l q_p q_r, j <= l <= p <= r."""
    rows = [(a, b, c, d) for a in range(n) for b in range(a, n) for c in range(b, n) for d in range(c, n)]
    out = np.array(rows, dtype=int).reshape(-1, 4)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=32)
def gradient_map(n: int) -> scipy.sparse.csr_matrix:
    """Sparse G (n (n_quad + n_cubic), n_cubic + n_quartic): energy coefficients -> force.

    Row i (n_quad + n_cubic) + m is the coefficient of force monomial m (quadratic first, then
    cubic, as [E2 E3] of :class:`~simulator.rom.polynomial.ModalPolynomial`) in equation i; the
    energy columns are the cubic then the quartic monomials.  d(q^e)/dq_i = e_i q^(e - 1_i).
    """
    t = monomial_tables(n)
    qlut, clut = _quad_lookup(n), _cubic_lookup(n)
    width = t.n_quad + t.n_cubic
    rows, cols, vals = [], [], []
    for offset, table, lut, start in ((0, t.cubic, qlut, 0), (t.n_cubic, quartic_table(n), clut, t.n_quad)):
        for e, mono in enumerate(table):
            mono = [int(v) for v in mono]
            for i in sorted(set(mono)):
                rest = list(mono)
                rest.remove(i)
                rows.append(i * width + start + int(lut[tuple(rest)]))
                cols.append(offset + e)
                vals.append(float(mono.count(i)))
    return scipy.sparse.csr_matrix((vals, (rows, cols)), shape=(n * width, t.n_cubic + n_quartic(n)))


def force_coefficients(energy: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(E2 (n, n_quad), E3 (n, n_cubic)) of the energy coefficients a (n_cubic + n_quartic,)."""
    t = monomial_tables(n)
    flat = (gradient_map(n) @ np.asarray(energy, float)).reshape(n, t.n_quad + t.n_cubic)
    return flat[:, : t.n_quad].copy(), flat[:, t.n_quad :].copy()


def energy_monomials(q: np.ndarray) -> np.ndarray:
    """Cubic then quartic monomials (..., n_cubic + n_quartic) of q (..., n)."""
    q = np.asarray(q, float)
    q4 = quartic_table(q.shape[-1])
    _, m3 = monomials(q)
    m4 = q[..., q4[:, 0]] * q[..., q4[:, 1]] * q[..., q4[:, 2]] * q[..., q4[:, 3]]
    return np.concatenate([m3, m4], axis=-1)


def energy_monomial_mask(n: int, spanwise: list[int] | np.ndarray = (),
                         linear_only: list[int] | np.ndarray = ()) -> np.ndarray:
    """(n_cubic + n_quartic,) bool: the energy monomials identified (module docstring).

    spanwise    : coordinates that enter only cubic monomials with exactly one of them and two
                  of the other (non-``linear_only``) coordinates
    linear_only : coordinates in no nonlinear monomial (residual flexibility)
    """
    t = monomial_tables(n)
    span = np.isin(np.arange(n), np.asarray(spanwise, int))
    lin = np.isin(np.arange(n), np.asarray(linear_only, int))
    cubic_span = span[t.cubic].sum(axis=1)
    cubic = ~lin[t.cubic].any(axis=1) & (cubic_span <= 1)
    q4 = quartic_table(n)
    quartic = ~lin[q4].any(axis=1) & ~span[q4].any(axis=1)
    return np.concatenate([cubic, quartic])


@dataclass(frozen=True)
class EnergyFit:
    """Least-squares strain-energy polynomial.

    energy             : (n_cubic + n_quartic,)  coefficients a of the cubic then quartic monomials
    E2, E3             : (n, n_quad), (n, n_cubic)  the force coefficients dU/dq (Eq. 2)
    relative_residual  : weighted ||G a - B|| / ||B|| over the fitted equations
    equation_residual  : (n,) the same per equation (nan for equations not fitted)
    condition_number   : sqrt of the condition number of the scaled normal matrix (that of the
                         scaled design matrix) over the identified monomials
    n_unknowns         : identified energy monomials
    n_samples          : samples (states)
    """

    energy: np.ndarray
    E2: np.ndarray
    E3: np.ndarray
    relative_residual: float
    equation_residual: np.ndarray
    condition_number: float
    n_unknowns: int
    n_samples: int


@dataclass(frozen=True)
class EnergyDesign:
    """The weighted least-squares problem of an energy fit, in the scaled coordinates x = q / scale.

    normal, rhs : (n_inc, n_inc), (n_inc,)  normal equations A^T A, A^T b over the identified
                  energy monomials (of x; the columns of ``include``)
    b2          : (n,) sum of the squared weighted right-hand side of each equation (0 if not fitted)
    scale       : (n,)  the coordinates' largest sample amplitude (1 where zero)
    include     : (n_cubic + n_quartic,) bool
    equations   : (n_eq,) int  the fitted equations
    block       : i -> (A_i (k, n_inc), b_i (k,)), the weighted rows of equation i
    n_samples   : k
    """

    normal: np.ndarray
    rhs: np.ndarray
    b2: np.ndarray
    scale: np.ndarray
    include: np.ndarray
    equations: np.ndarray
    block: object
    n_samples: int


def energy_design(q: np.ndarray, residual_force: np.ndarray, stiffness: np.ndarray, *,
                  include: np.ndarray | None = None, equations: np.ndarray | list[int] | None = None,
                  sample_weights: np.ndarray | None = None,
                  equation_weights: np.ndarray | None = None) -> EnergyDesign:
    """The normal equations of :func:`fit_strain_energy` (arguments as there)."""
    Q = np.atleast_2d(np.asarray(q, float))
    B = np.atleast_2d(np.asarray(residual_force, float))
    k, n = Q.shape
    t = monomial_tables(n)
    n_e = t.n_cubic + n_quartic(n)
    include = np.ones(n_e, bool) if include is None else np.asarray(include, bool)
    eqs = np.arange(n) if equations is None else np.asarray(equations, int)
    scale = np.max(np.abs(Q), axis=0)
    scale[~(scale > 0)] = 1.0
    X = Q / scale  # O(1) coordinates; U(q) = U~(x) with a_m = a~_m / prod(scale of monomial m)
    m2, m3 = monomials(X)
    Z = np.hstack([m2, m3])  # (k, n_quad + n_cubic) force monomials of x
    G = gradient_map(n)[:, include].tocsc()
    width = t.n_quad + t.n_cubic
    w_eq = (1.0 / np.sqrt(np.abs(np.diag(stiffness))) if equation_weights is None
            else np.asarray(equation_weights, float))
    w_s = np.ones(k) if sample_weights is None else np.asarray(sample_weights, float)

    def block(i):  # weighted design rows and right-hand side of equation i
        Gi = G[i * width : (i + 1) * width]  # (width, n_inc); dU/dq_i = (1 / s_i) dU~/dx_i
        return (np.asarray((Gi.T @ Z.T).T) * (w_eq[i] / scale[i] * w_s)[:, None],
                B[:, i] * w_eq[i] * w_s)

    N = np.zeros((G.shape[1], G.shape[1]))
    rhs = np.zeros(G.shape[1])
    b2 = np.zeros(n)
    for i in eqs:  # normal equations accumulated per equation (the stacked matrix is large)
        Ai, bi = block(i)
        N += Ai.T @ Ai
        rhs += Ai.T @ bi
        b2[i] = float(bi @ bi)
    return EnergyDesign(N, rhs, b2, scale, include, eqs, block, k)


def ridge(design: EnergyDesign, tikhonov: float) -> tuple[np.ndarray, float, float]:
    """(normal matrix with the ridge tikhonov^2 s_max^2 I added, s_max^2, s_min^2) of ``design``."""
    evals = np.linalg.eigvalsh(design.normal)
    smax2 = max(float(evals[-1]), np.finfo(float).tiny)
    return design.normal + (tikhonov**2) * smax2 * np.eye(len(design.rhs)), smax2, float(evals[0])


def energy_fit(design: EnergyDesign, x: np.ndarray, smax2: float, smin2: float) -> EnergyFit:
    """The EnergyFit of the scaled coefficients x (n_inc,) of the identified monomials."""
    n = len(design.scale)
    per_eq = np.full(n, np.nan)
    total_r = 0.0
    for i in design.equations:
        Ai, bi = design.block(i)
        r2 = float(np.sum((Ai @ x - bi) ** 2))
        total_r += r2
        per_eq[i] = np.sqrt(r2 / design.b2[i]) if design.b2[i] > 0 else np.nan
    energy = np.zeros(len(design.include))
    energy[design.include] = x / energy_monomials(design.scale[None, :])[0][design.include]
    E2, E3 = force_coefficients(energy, n)
    return EnergyFit(
        energy=energy, E2=E2, E3=E3,
        relative_residual=float(np.sqrt(total_r / max(float(design.b2.sum()), np.finfo(float).tiny))),
        equation_residual=per_eq,
        condition_number=float(np.sqrt(smax2 / smin2)) if smin2 > 0 else float("inf"),
        n_unknowns=int(np.count_nonzero(design.include)), n_samples=design.n_samples,
    )


def fit_strain_energy(
    q: np.ndarray,
    residual_force: np.ndarray,
    stiffness: np.ndarray,
    *,
    include: np.ndarray | None = None,
    equations: np.ndarray | list[int] | None = None,
    sample_weights: np.ndarray | None = None,
    equation_weights: np.ndarray | None = None,
    tikhonov: float = 1e-7,
) -> EnergyFit:
    """Energy coefficients whose gradient best matches the samples' nonlinear modal force.

    q              : (k, n)   modal coordinates of the samples
    residual_force : (k, n)   F_k - E1 q_k (generalised forces)
    stiffness      : (n, n)   E1; equation i is weighted by 1 / sqrt(E1_ii) (energy norm)
    include        : (n_cubic + n_quartic,) bool energy monomials identified (default all)
    equations      : equations fitted (default all); the others still get the gradient terms of
                     the identified monomials, so ``include`` must leave their coordinates out
                     if their equations are to stay linear
    sample_weights : (k,) optional extra weight of each sample
    equation_weights : (n,) weight of each equation (default 1 / sqrt(E1_ii))
    tikhonov       : ridge parameter relative to the largest singular value of the scaled
                     design matrix (coordinates scaled by their largest sample amplitude)
    """
    design = energy_design(q, residual_force, stiffness, include=include, equations=equations,
                           sample_weights=sample_weights, equation_weights=equation_weights)
    N, smax2, smin2 = ridge(design, tikhonov)
    x = scipy.linalg.solve(N, design.rhs, assume_a="pos")
    return energy_fit(design, x, smax2, smin2)


def strain_energy_value(E1: np.ndarray, energy: np.ndarray, q: np.ndarray) -> np.ndarray:
    """U(q) = 1/2 q^T E1 q + a . mu(q) for q (n,) or (k, n) (the direct evaluation of the energy
    polynomial, independent of :meth:`simulator.rom.model.NonlinearROM.strain_energy`)."""
    q = np.asarray(q, float)
    return 0.5 * np.einsum("...i,ij,...j->...", q, E1, q) + energy_monomials(q) @ np.asarray(energy, float)


def fit_energy_regression(q: np.ndarray, modal_force: np.ndarray, stiffness: np.ndarray,
                          linear_only: list[int], relative: bool, tikhonov: float,
                          fit: Callable[..., EnergyFit] | None = None) -> RegressionResult:
    """The conservative identification of :func:`simulator.rom.identify.fit_rom`: the energy
    fitted to the equations of every coordinate not in ``linear_only``, reported as a
    RegressionResult (E2, E3, the fit's residual and condition number).

    q : (k, n) states;  modal_force : (k, n) their modal loads F_k;  stiffness : E1 (n, n).
    relative : weight each sample by 1 / sqrt(sum_i F_i^2 / E1_ii) (its load's energy norm)
    fit      : the fit, with the arguments of :func:`fit_strain_energy` (default: that one, the
               general polynomial; :func:`simulator.rom.energy_sos.fit_strain2` for the
               second-order strain form)
    """
    Q = np.asarray(q, float)
    F = np.asarray(modal_force, float)
    E1 = np.asarray(stiffness, float)
    n = Q.shape[1]
    others = sorted(set(int(i) for i in linear_only))
    fitted = [i for i in range(n) if i not in others]
    weights = None
    if relative:
        norm = np.sqrt(np.sum(F[:, fitted] ** 2 / np.abs(np.diag(E1))[fitted], axis=1))
        weights = 1.0 / np.maximum(norm, 1e-12 * max(float(norm.max()), 1e-300))
    fit = (fit or fit_strain_energy)(Q, F - Q @ E1.T, E1, include=energy_monomial_mask(n, [], others),
                                     equations=fitted, sample_weights=weights, tikhonov=tikhonov)
    scale = np.max(np.abs(Q), axis=0)
    return RegressionResult(
        E2=fit.E2, E3=fit.E3, scale=np.where(scale > 0, scale, 1.0),
        relative_residual=fit.relative_residual, equation_residual=fit.equation_residual,
        condition_number=fit.condition_number, effective_condition=fit.condition_number,
        rank=fit.n_unknowns, n_samples=fit.n_samples, n_unknowns=fit.n_unknowns,
        tikhonov=float(tikhonov), singular_values=np.zeros(0),
    )
