"""Second-order strain form of the modal strain energy: bounded below by construction.

    U(q) = 1/2 q^T E1 q + q_b^T S C m2(q_b) + 1/2 m2(q_b)^T (C^T S C + R^T R) m2(q_b)
         = 1/2 (q_s + E1_ss^-1 E1_sb q_b)^T E1_ss (...) + 1/2 e^T S e + 1/2 |R m2(q_b)|^2,
    e = q_b + C m2(q_b),   S = E1_bb - E1_bs E1_ss^-1 E1_sb  (the Schur complement)

q_b : the coordinates with nonlinear terms (bending/torsion), q_s : the others (residual
flexibility, linear only), m2(q_b) : their n_m2 = n_b (n_b + 1) / 2 quadratic monomials (the
order of :func:`simulator.rom.polynomial.monomials`), C : (n_b, n_m2), R : (r, n_m2).  U >= 0
for every q (E1 positive definite), so no conservative motion can run away in it.  It is a beam's
strain energy with strains correct to second order (e = q + C m2, e.g. the flap curvature picking
up chord x torsion products): the cubic q_b^T S C m2 softens, the quartic pays for it.  Expanded,
it is the cubic + quartic energy polynomial of :mod:`simulator.rom.energy` (E2, E3 follow from
:func:`~simulator.rom.energy.force_coefficients`), and it is the general Gram form
z^T G z / 2, z = [q; m2], G positive semidefinite with its quadratic block fixed by E1: the
sum-of-squares energies with this quadratic part.

Fit (:func:`fit_strain2`): the least squares of :func:`simulator.rom.energy.fit_strain_energy`
(same data, weights and ridge, in the scaled coordinates x = q / scale), a convex quadratic in
the energy coefficients a, minimised over a = a(C, R).  a is linear in the Gram matrix, so the
problem is convex in G (an SOS fit): ADMM on G (affine least squares with G_11 fixed, then the
projection on the PSD cone) gives C and a low-rank R, which Levenberg-Marquardt on C, R (a
quadratic in them, analytic Jacobian) polishes.  Measured fits: docs/rom_training.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
import scipy.sparse

from .energy import EnergyFit, energy_design, energy_fit, n_quartic, quartic_table, ridge
from .polynomial import monomial_tables, monomials


@lru_cache(maxsize=16)
def gram_maps(n: int, coords: tuple[int, ...]) -> tuple[scipy.sparse.csr_matrix, scipy.sparse.csr_matrix]:
    """Sparse (T3 (n_e, n_b n_m2), T4 (n_e, n_m2^2)), n_e = n_cubic + n_quartic of n coordinates:
    the energy coefficients of q_b^T A m2 = T3 vec(A) and of 1/2 m2^T P m2 = T4 vec(P) (row-major
    vec; A (n_b, n_m2), P (n_m2, n_m2)); q_b = q[coords], m2 = m2(q_b)."""
    b = np.asarray(coords, int)
    t, pairs = monomial_tables(n), monomial_tables(len(b)).quad
    cubic = {tuple(int(v) for v in m): i for i, m in enumerate(t.cubic)}
    quartic = {tuple(int(v) for v in m): t.n_cubic + i for i, m in enumerate(quartic_table(n))}
    nb, nm = len(b), len(pairs)
    r3 = [cubic[tuple(sorted((b[i], b[j], b[l])))] for i in range(nb) for j, l in pairs]
    r4 = [quartic[tuple(sorted((b[j], b[l], b[o], b[p])))] for j, l in pairs for o, p in pairs]
    n_e = t.n_cubic + n_quartic(n)
    T3 = scipy.sparse.csr_matrix((np.ones(nb * nm), (r3, np.arange(nb * nm))), shape=(n_e, nb * nm))
    T4 = scipy.sparse.csr_matrix((np.full(nm * nm, 0.5), (r4, np.arange(nm * nm))), shape=(n_e, nm * nm))
    return T3, T4


def schur_stiffness(E1: np.ndarray, coords) -> np.ndarray:
    """S (n_b, n_b) = E1_bb - E1_bs E1_ss^-1 E1_sb of E1 (n, n) on ``coords``."""
    E1 = np.asarray(E1, float)
    b = np.asarray(coords, int)
    s = np.setdiff1d(np.arange(E1.shape[0]), b)
    if not len(s):
        return E1[np.ix_(b, b)].copy()
    return E1[np.ix_(b, b)] - E1[np.ix_(b, s)] @ np.linalg.solve(E1[np.ix_(s, s)], E1[np.ix_(s, b)])


def strain2_energy(S: np.ndarray, C: np.ndarray, R: np.ndarray, n: int, coords) -> np.ndarray:
    """Energy coefficients (n_cubic + n_quartic,) of the cubic and quartic part of the strain-2
    form (module docstring) over n coordinates: S (n_b, n_b), C (n_b, n_m2), R (r, n_m2)."""
    T3, T4 = gram_maps(n, tuple(int(c) for c in coords))
    SC = S @ C
    return T3 @ SC.ravel() + T4 @ (C.T @ SC + R.T @ R).ravel()


def strain2_value(E1: np.ndarray, C: np.ndarray, R: np.ndarray, coords, q: np.ndarray) -> np.ndarray:
    """U(q) of the strain-2 form evaluated as the sum of squares, for q (n,) or (k, n)."""
    q = np.asarray(q, float)
    b = np.asarray(coords, int)
    s = np.setdiff1d(np.arange(q.shape[-1]), b)
    S = schur_stiffness(E1, b)
    m2, _ = monomials(q[..., b])
    e = q[..., b] + m2 @ C.T
    u = 0.5 * np.einsum("...i,ij,...j->...", e, S, e) + 0.5 * np.sum((m2 @ R.T) ** 2, axis=-1)
    if len(s):
        E1 = np.asarray(E1, float)
        v = q[..., s] + q[..., b] @ np.linalg.solve(E1[np.ix_(s, s)], E1[np.ix_(s, b)]).T
        u = u + 0.5 * np.einsum("...i,ij,...j->...", v, E1[np.ix_(s, s)], v)
    return u


@dataclass(frozen=True)
class Strain2Fit:
    """:func:`fit_strain2`: fit (the EnergyFit of the expanded polynomial), the factors in the
    coordinates q: C (n_b, n_m2), R (r, n_m2); coords (n_b,); the general polynomial fit's
    relative residual on the same problem; the Levenberg-Marquardt iterations taken."""

    fit: EnergyFit
    C: np.ndarray
    R: np.ndarray
    coords: np.ndarray
    polynomial_residual: float
    iterations: int


def _jacobian_maps(T3, T4, S):
    """The constant part d a / d vec C of the cubic (n_inc, n_b n_m2) and the column blocks
    T4[:, m n_m2 : (m + 1) n_m2] of the quartic map."""
    nm = int(round(np.sqrt(T4.shape[1])))
    T4c = T4.tocsc()
    return ((T3 @ scipy.sparse.kron(S, scipy.sparse.identity(nm), format="csr")).toarray(),
            [T4c[:, m * nm : (m + 1) * nm].tocsr() for m in range(nm)])


def _jacobian(maps, S, C, R) -> np.ndarray:
    """d a / d [vec C, vec R] (n_inc, n_b n_m2 + r n_m2) of a = T3 vec(S C) + T4 vec(C^T S C + R^T R)
    (``maps`` from :func:`_jacobian_maps`)."""
    J3, blocks = maps
    nm = C.shape[1]

    def quartic(Y):  # d(1/2 m2^T P m2)/dY_km for P = Y^T W Y: 2 T4[:, m, :] (W Y)[k, :]
        out = np.empty((J3.shape[0], Y.shape[0], nm))
        for m, Tm in enumerate(blocks):
            out[:, :, m] = 2.0 * (Tm @ Y.T)
        return out.reshape(J3.shape[0], -1)

    return np.hstack([J3 + quartic(S @ C), quartic(R)])


def fit_strain2(q: np.ndarray, residual_force: np.ndarray, stiffness: np.ndarray, *,
                include: np.ndarray | None = None, equations=None, sample_weights=None,
                equation_weights=None, tikhonov: float = 1e-7, **options) -> EnergyFit:
    """The strain-2 energy (module docstring) whose gradient best matches the samples' nonlinear
    modal force: arguments as :func:`simulator.rom.energy.fit_strain_energy`, whose least squares
    (and ridge) it minimises over C, R; the coordinates of m2 are the fitted ``equations``, and
    ``include`` must admit every energy monomial of them and no other.  ``options``: those of
    :func:`fit_strain2_factors`.  Returns the EnergyFit of the expanded polynomial."""
    return fit_strain2_factors(q, residual_force, stiffness, include=include, equations=equations,
                               sample_weights=sample_weights, equation_weights=equation_weights,
                               tikhonov=tikhonov, **options).fit


def _admm_gram(A, N, rhs, S, nb, nm, rho, iterations):
    """(X (n_b, n_m2), Y (n_m2, n_m2)) of a Gram matrix G = [[S, X], [X^T, Y]] >= 0 approximately
    minimising a^T N a - 2 rhs^T a, a = A [vec X, vec Y] (ADMM: the affine least squares with
    G_11 = S by Woodbury, A having one entry per column; the PSD projection by eigenvalues)."""
    Wd = np.concatenate([np.full(nb * nm, 2.0), np.ones(nm * nm)])  # Frobenius weights of X, Y in G
    Dinv = 1.0 / (rho * Wd)
    L = np.linalg.cholesky(N)
    delta = np.asarray(A.multiply(A) @ Dinv).ravel()  # A D^-1 A^T is diagonal
    K = scipy.linalg.cho_factor(0.5 * np.eye(len(rhs)) + L.T @ (delta[:, None] * L))
    ATr = 2.0 * (A.T @ rhs)
    dim = nb + nm
    Z = np.zeros((dim, dim))
    Z[:nb, :nb] = S
    U = np.zeros((dim, dim))
    for _ in range(iterations):
        V = Z - U
        V22 = 0.5 * (V[nb:, nb:] + V[nb:, nb:].T)
        h = ATr + rho * Wd * np.concatenate([V[:nb, nb:].ravel(), V22.ravel()])
        y = Dinv * h
        g = y - Dinv * (A.T @ (L @ scipy.linalg.cho_solve(K, L.T @ (A @ y))))
        X, Y = g[: nb * nm].reshape(nb, nm), g[nb * nm :].reshape(nm, nm)
        G = np.block([[S, X], [X.T, Y]])
        w, E = np.linalg.eigh(0.5 * (G + U + (G + U).T))
        Z = (E * np.maximum(w, 0.0)) @ E.T
        U = U + G - Z
    return Z[:nb, nb:], Z[nb:, nb:]


def _levenberg_marquardt(coefficients, jacobian, N, rhs, theta, max_iter, tol, b2):
    """theta minimising a^T N a - 2 rhs^T a, a = coefficients(theta) (Levenberg-Marquardt on the
    Gauss-Newton model); returns (theta, a, iterations)."""
    x = coefficients(theta)
    phi, lam, it = float(x @ N @ x - 2.0 * rhs @ x), 1e-3, 0
    for it in range(1, max_iter + 1):
        J = jacobian(theta)
        g = J.T @ (N @ x - rhs)
        H = J.T @ (N @ J)
        diag = np.maximum(np.diag(H), 1e-12 * max(float(np.diag(H).max()), 1e-300))
        while lam < 1e12:
            step = -np.linalg.solve(H + lam * np.diag(diag), g)
            x_new = coefficients(theta + step)
            phi_new = float(x_new @ N @ x_new - 2.0 * rhs @ x_new)
            if phi_new < phi:
                break
            lam *= 10.0
        if not phi_new < phi:
            break
        gain = phi - phi_new
        theta, x, phi, lam = theta + step, x_new, phi_new, max(lam / 3.0, 1e-9)
        if gain < tol * max(phi + b2, 1e-300):
            break
    return theta, x, it


def fit_strain2_factors(q: np.ndarray, residual_force: np.ndarray, stiffness: np.ndarray, *,
                        include: np.ndarray | None = None, equations=None, sample_weights=None,
                        equation_weights=None, tikhonov: float = 1e-7, rank: int | None = None,
                        admm_iterations: int = 400, admm_rho: float = 1e-6, max_iter: int = 30,
                        tol: float = 1e-8) -> Strain2Fit:
    """:func:`fit_strain2` with the factors C, R (in q).

    The least squares is convex in the Gram matrix G = [[S, S C], [C^T S, C^T S C + R^T R]]: ADMM
    on G (``admm_iterations``, penalty ``admm_rho`` relative to the largest eigenvalue of the
    normal matrix) gives C and R (the positive part of the Schur block, ``rank`` rows at most:
    default its eigenvalues above 1e-6 of the largest), which ``max_iter`` Levenberg-Marquardt
    iterations on C, R then polish (relative gain ``tol``)."""
    E1 = np.asarray(stiffness, float)
    n = E1.shape[0]
    coords = tuple(range(n)) if equations is None else tuple(sorted(int(i) for i in equations))
    T3f, T4f = gram_maps(n, coords)
    reach = np.asarray(abs(T3f).sum(axis=1) + abs(T4f).sum(axis=1)).ravel() > 0
    include = reach if include is None else np.asarray(include, bool)
    if not np.array_equal(include, reach):
        raise ValueError("fit_strain2: include must be every energy monomial of the fitted coordinates")
    design = energy_design(q, residual_force, E1, include=include, equations=list(coords),
                           sample_weights=sample_weights, equation_weights=equation_weights)
    N, smax2, smin2 = ridge(design, tikhonov)
    N, rhs, b2 = N / smax2, design.rhs / smax2, float(design.b2.sum()) / smax2  # O(1) objective
    b = np.asarray(coords, int)
    d = design.scale
    S = schur_stiffness(d[:, None] * E1 * d[None, :], b)  # in x = q / scale
    T3, T4 = T3f[include], T4f[include]
    nb = len(b)
    nm = nb * (nb + 1) // 2
    X, Y = _admm_gram(scipy.sparse.hstack([T3, T4]).tocsr(), N, rhs, S, nb, nm, admm_rho, admm_iterations)
    C = np.linalg.solve(S, X)
    w, V = np.linalg.eigh(0.5 * (Y + Y.T) - X.T @ C)
    keep = np.argsort(w)[::-1][: (int(np.sum(w > 1e-6 * max(w.max(), 0.0))) if rank is None else int(rank))]
    R = np.sqrt(np.maximum(w[keep], 0.0))[:, None] * V[:, keep].T
    r = R.shape[0]

    def unpack(theta):
        return theta[: nb * nm].reshape(nb, nm), theta[nb * nm :].reshape(r, nm)

    def coefficients(theta):
        Ct, Rt = unpack(theta)
        SC = S @ Ct
        return T3 @ SC.ravel() + T4 @ (Ct.T @ SC + Rt.T @ Rt).ravel()

    maps = _jacobian_maps(T3, T4, S)
    theta, x, it = _levenberg_marquardt(coefficients, lambda th: _jacobian(maps, S, *unpack(th)), N, rhs,
                                        np.concatenate([C.ravel(), R.ravel()]), max_iter, tol, b2)
    Ct, Rt = unpack(theta)
    x2 = np.asarray(monomials(d[None, b])[0])[0]  # scales of m2
    fit = energy_fit(design, x, smax2, smin2)
    poly = energy_fit(design, scipy.linalg.solve(N, rhs, assume_a="pos"), smax2, smin2)
    return Strain2Fit(fit=fit, C=d[b][:, None] * Ct / x2[None, :], R=Rt / x2[None, :],
                      coords=b, polynomial_residual=poly.relative_residual, iterations=it)
