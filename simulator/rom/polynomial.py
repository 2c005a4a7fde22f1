"""Modal nonlinear stiffness of the structural ROM (seed paper Eq. 2 and 5).

The modal internal force of the reduced model is a cubic polynomial in the modal coordinates::

    F_i(q) = E1_ij q_j + E2_ijl q_j q_l + E3_ijlp q_j q_l q_p          (summation implied)

The quadratic and cubic tensors are symmetric in their trailing indices, so only the unique
monomials are stored:

    quadratic  q_j q_l        with j <= l            n_quad  = n (n + 1) / 2
    cubic      q_j q_l q_p    with j <= l <= p       n_cubic = n (n + 1) (n + 2) / 6

``E2`` is (n, n_quad) and ``E3`` is (n, n_cubic); column m of ``E2`` multiplies monomial m of the
table ``quad`` (rows (j, l)), and likewise for ``E3`` and ``cubic``.  A coefficient here is the sum
of all the full-tensor entries that multiply the same monomial (e.g. E2[i, (j, l)] =
E2_ijl + E2_ilj for j != l), which is what regression identifies.

Evaluation is vectorised and allocation-light: all monomials of degree 1..3 come from one
fancy-indexed triple product of the extended vector [1, q], and force and analytic tangent are one
matrix-vector product each (tables precomputed per number of modes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.sparse


@dataclass(frozen=True)
class MonomialTables:
    """Index tables of the unique monomials of n modal coordinates.

    quad        : (n_quad, 2) int    (j, l), j <= l, lexicographic
    cubic       : (n_cubic, 3) int   (j, l, p), j <= l <= p, lexicographic
    triple      : (n + n_quad + n_cubic, 3) int  indices into the extended vector v = [1, q]
                  such that prod(v[triple], axis=1) = [q, quad monomials, cubic monomials]
    quad_deriv  : (n_quad, n, n) float   d(q_j q_l)/dq_k = sum_r quad_deriv[m, k, r] q_r
    cubic_deriv : (n_cubic, n, n_quad) float   d(q_j q_l q_p)/dq_k = sum_r cubic_deriv[m, k, r] m2_r
    """

    n: int
    quad: np.ndarray
    cubic: np.ndarray
    triple: np.ndarray
    quad_deriv: np.ndarray
    cubic_deriv: np.ndarray

    @property
    def n_quad(self) -> int:
        return int(self.quad.shape[0])

    @property
    def n_cubic(self) -> int:
        return int(self.cubic.shape[0])

    def quad_position(self, j: int, l: int) -> int:
        """Column of monomial q_j q_l (any order of j, l)."""
        j, l = sorted((int(j), int(l)))
        return int(_quad_lookup(self.n)[j, l])

    def cubic_position(self, j: int, l: int, p: int) -> int:
        """Column of monomial q_j q_l q_p (any order)."""
        j, l, p = sorted((int(j), int(l), int(p)))
        return int(_cubic_lookup(self.n)[j, l, p])


def n_quadratic(n: int) -> int:
    return n * (n + 1) // 2


def n_cubic(n: int) -> int:
    return n * (n + 1) * (n + 2) // 6


@lru_cache(maxsize=64)
def _quad_lookup(n: int) -> np.ndarray:
    table = -np.ones((n, n), dtype=int)
    m = 0
    for j in range(n):
        for l in range(j, n):
            table[j, l] = table[l, j] = m
            m += 1
    return table


@lru_cache(maxsize=64)
def _cubic_lookup(n: int) -> np.ndarray:
    table = -np.ones((n, n, n), dtype=int)
    m = 0
    for j in range(n):
        for l in range(j, n):
            for p in range(l, n):
                for perm in {(j, l, p), (j, p, l), (l, j, p), (l, p, j), (p, j, l), (p, l, j)}:
                    table[perm] = m
                m += 1
    return table


@lru_cache(maxsize=64)
def _sparse_derivatives(n: int):
    """quad_deriv and cubic_deriv of :func:`monomial_tables` as sparse (n_quad, n n) and
    (n_cubic, n n_quad) matrices (cached)."""
    t = monomial_tables(n)
    return (scipy.sparse.csr_matrix(t.quad_deriv.reshape(t.n_quad, -1)),
            scipy.sparse.csr_matrix(t.cubic_deriv.reshape(t.n_cubic, -1)))


@lru_cache(maxsize=64)
def monomial_tables(n: int) -> MonomialTables:
    """Index and derivative tables for n modal coordinates (cached; read-only arrays)."""
    if n < 1:
        raise ValueError("need at least one modal coordinate")
    qlut = _quad_lookup(n)
    quad = np.array([(j, l) for j in range(n) for l in range(j, n)], dtype=int).reshape(-1, 2)
    cubic = np.array(
        [(j, l, p) for j in range(n) for l in range(j, n) for p in range(l, n)], dtype=int
    ).reshape(-1, 3)
    nq, nc = quad.shape[0], cubic.shape[0]
    # v = [1, q]: index 0 is the constant one, index k + 1 is q_k.
    linear_rows = np.column_stack([np.arange(n) + 1, np.zeros(n, int), np.zeros(n, int)])
    quad_rows = np.column_stack([quad + 1, np.zeros(nq, int)])
    triple = np.vstack([linear_rows, quad_rows, cubic + 1]).astype(np.intp)

    quad_deriv = np.zeros((nq, n, n))
    for m, (a, b) in enumerate(quad):
        quad_deriv[m, a, b] += 1.0
        quad_deriv[m, b, a] += 1.0
    cubic_deriv = np.zeros((nc, n, nq))
    for m, (a, b, c) in enumerate(cubic):
        cubic_deriv[m, a, qlut[b, c]] += 1.0
        cubic_deriv[m, b, qlut[a, c]] += 1.0
        cubic_deriv[m, c, qlut[a, b]] += 1.0
    for arr in (quad, cubic, triple, quad_deriv, cubic_deriv):
        arr.setflags(write=False)
    return MonomialTables(n, quad, cubic, triple, quad_deriv, cubic_deriv)


def monomials(q: np.ndarray, tables: MonomialTables | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Quadratic and cubic monomials of q.

    q : (n,) or (k, n)  ->  (m2 (..., n_quad), m3 (..., n_cubic))
    """
    q = np.asarray(q, dtype=float)
    n = q.shape[-1]
    t = tables or monomial_tables(n)
    m2 = q[..., t.quad[:, 0]] * q[..., t.quad[:, 1]]
    m3 = m2[..., _cubic_from_quad(n)] * q[..., t.cubic[:, 2]]
    return m2, m3


@lru_cache(maxsize=64)
def _cubic_from_quad(n: int) -> np.ndarray:
    t = monomial_tables(n)
    idx = _quad_lookup(n)[t.cubic[:, 0], t.cubic[:, 1]].astype(np.intp)
    idx.setflags(write=False)
    return idx


@dataclass(frozen=True)
class ModalPolynomial:
    """Cubic modal internal force F(q) = E1 q + E2 m2(q) + E3 m3(q) and its analytic tangent.

    E1 : (n_out, n)        linear modal stiffness [generalised force per unit modal coordinate]
    E2 : (n_out, n_quad)   coefficients of the unique quadratic monomials
    E3 : (n_out, n_cubic)  coefficients of the unique cubic monomials
    Units follow the basis normalisation: F is a generalised force, q a modal amplitude.  The
    stiffness is square (n_out = n); a rectangular E1 gives any cubic vector map of q (used for
    the nonlinear displacement expansion), with ``tangent`` its (n_out, n) Jacobian.
    """

    E1: np.ndarray
    E2: np.ndarray
    E3: np.ndarray
    _coef: np.ndarray = field(init=False, repr=False, compare=False)
    _tcoef: np.ndarray = field(init=False, repr=False, compare=False)
    _triple: np.ndarray = field(init=False, repr=False, compare=False)
    _v: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        E1 = np.array(self.E1, dtype=float)
        if E1.ndim == 1:
            E1 = np.diag(E1)
        n_out, n = E1.shape
        t = monomial_tables(n)
        E2 = np.array(self.E2, dtype=float).reshape(n_out, t.n_quad)
        E3 = np.array(self.E3, dtype=float).reshape(n_out, t.n_cubic)
        for arr in (E1, E2, E3):
            arr.setflags(write=False)
        object.__setattr__(self, "E1", E1)
        object.__setattr__(self, "E2", E2)
        object.__setattr__(self, "E3", E3)
        # Force: F = [E1 E2 E3] @ z, z = [q, m2, m3] = prod(v[triple]), v = [1, q].
        object.__setattr__(self, "_coef", np.ascontiguousarray(np.hstack([E1, E2, E3])))
        # Tangent: T[i, k] = E1[i, k] + G2[i, k, :] @ q + G3[i, k, :] @ m2 = Tc[(i,k), :] @ [1, q, m2].
        D2, D3 = _sparse_derivatives(n)  # G = E @ D, D with at most 3 entries per monomial
        G2 = np.asarray((D2.T @ E2.T).T).reshape(n_out, n, n)
        G3 = np.asarray((D3.T @ E3.T).T).reshape(n_out, n, t.n_quad)
        tcoef = np.concatenate([E1[:, :, None], G2, G3], axis=2).reshape(n_out * n, 1 + n + t.n_quad)
        object.__setattr__(self, "_tcoef", np.ascontiguousarray(tcoef))
        object.__setattr__(self, "_triple", t.triple)
        object.__setattr__(self, "_v", np.ones(n + 1))

    @property
    def n(self) -> int:
        """Number of modal coordinates."""
        return int(self.E1.shape[1])

    @property
    def n_out(self) -> int:
        return int(self.E1.shape[0])

    def rows(self, index: np.ndarray) -> "ModalPolynomial":
        """The map restricted to some output rows."""
        index = np.asarray(index, dtype=int)
        return ModalPolynomial(self.E1[index], self.E2[index], self.E3[index])

    @property
    def tables(self) -> MonomialTables:
        return monomial_tables(self.n)

    def _z(self, q: np.ndarray) -> np.ndarray:
        v = np.empty(self.n + 1)
        v[0] = 1.0
        v[1:] = q
        w = v[self._triple]
        return w[:, 0] * w[:, 1] * w[:, 2]

    def force(self, q: np.ndarray) -> np.ndarray:
        """Modal internal force E1 q + f_nl(q); q (n,) -> (n,)."""
        return self._coef @ self._z(q)

    def nonlinear_force(self, q: np.ndarray) -> np.ndarray:
        """f_nl(q) = E2 m2 + E3 m3 for q (n,) or a batch (k, n)."""
        m2, m3 = monomials(q)
        return m2 @ self.E2.T + m3 @ self.E3.T

    def tangent(self, q: np.ndarray) -> np.ndarray:
        """Analytic dF/dq (n, n), row i = equation, column k = coordinate."""
        return self.force_and_tangent(q)[1]

    def force_and_tangent(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(F (n_out,), dF/dq (n_out, n)) sharing one monomial evaluation."""
        n = self.n
        z = self._z(q)
        nq = n * (n + 1) // 2
        zt = np.empty(1 + n + nq)
        zt[0] = 1.0
        zt[1:] = z[: n + nq]
        return self._coef @ z, (self._tcoef @ zt).reshape(self.n_out, n)

    def transpose_product(self, q: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J(q)^T g (n,), d(J(q)^T g)/dq (n, n)) for a fixed g (n_out,), J = dF/dq: the
        gradient and Hessian of the scalar g . F(q) (the generalised force of loads g through a
        nonlinear displacement map F, and its load stiffness)."""
        n = self.n
        q = np.asarray(q, float)
        nq = n * (n + 1) // 2
        Tg = np.asarray(g, float) @ self._tcoef.reshape(self.n_out, n * (1 + n + nq))
        Tg = Tg.reshape(n, 1 + n + nq)  # J^T g = Tg @ [1, q, m2]
        m2, _ = monomials(q)
        dm2 = np.einsum("mjr,r->mj", self.tables.quad_deriv, q)  # d m2 / dq (n_quad, n)
        return Tg[:, 0] + Tg[:, 1 : 1 + n] @ q + Tg[:, 1 + n :] @ m2, Tg[:, 1 : 1 + n] + Tg[:, 1 + n :] @ dm2

    def full_tensors(self) -> tuple[np.ndarray, np.ndarray]:
        """Symmetric full tensors (E2_ijl (n_out,n,n), E3_ijlp (n_out,n,n,n)) with the same F(q)."""
        return unique_to_full(self.E2, self.E3)

    @staticmethod
    def from_full_tensors(E1: np.ndarray, E2full: np.ndarray, E3full: np.ndarray) -> "ModalPolynomial":
        """Build from full (not necessarily symmetric) tensors E2_ijl, E3_ijlp of Eq. 2."""
        E2, E3 = full_to_unique(E2full, E3full)
        return ModalPolynomial(E1, E2, E3)


def monomial_tables_size(n_quad: int) -> int:
    """Number of coordinates n with n (n + 1) / 2 == n_quad."""
    n = int(round((np.sqrt(8 * n_quad + 1) - 1) / 2))
    if n * (n + 1) // 2 != n_quad:
        raise ValueError(f"{n_quad} is not a triangular number")
    return n


def full_to_unique(E2full: np.ndarray, E3full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sum full-tensor entries onto the unique monomials: (m,n,n),(m,n,n,n) -> (m,nq),(m,nc)."""
    m, n = E2full.shape[0], E2full.shape[1]
    qlut, clut = _quad_lookup(n), _cubic_lookup(n)
    t = monomial_tables(n)
    E2 = np.zeros((m, t.n_quad))
    E3 = np.zeros((m, t.n_cubic))
    np.add.at(E2, (slice(None), qlut.ravel()), E2full.reshape(m, -1))
    np.add.at(E3, (slice(None), clut.ravel()), E3full.reshape(m, -1))
    return E2, E3


def unique_to_full(E2: np.ndarray, E3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Spread unique coefficients evenly over the symmetric full tensors."""
    n = monomial_tables_size(E2.shape[1])
    qlut, clut = _quad_lookup(n), _cubic_lookup(n)
    qcount = np.bincount(qlut.ravel(), minlength=E2.shape[1]).astype(float)
    ccount = np.bincount(clut.ravel(), minlength=E3.shape[1]).astype(float)
    E2full = (E2 / qcount)[:, qlut]
    E3full = (E3 / ccount)[:, clut]
    return E2full, E3full
