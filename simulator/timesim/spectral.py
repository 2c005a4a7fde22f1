"""Matrix functions of a diagonalisable state matrix for any step length, by its eigenvectors.

With ``A = V diag(lam) V^-1`` the exponential integrator functions of ``A h`` applied to a
matrix ``B`` are::

    h^k phi_k(A h) B = V diag(h^k phi_k(lam h)) V^-1 B,    phi_0(z) = e^z,
    phi_k(z) = sum_j z^j / (j + k)!  (phi_k(z) = (phi_{k-1}(z) - 1/(k-1)!) / z)

so once ``V`` and ``V^-1 B`` are known, a new length costs scalar functions of the eigenvalues
and one real matrix product, instead of the matrix exponential of an augmented matrix
(scaling and squaring: about six times the products).  The products are real: a conjugate pair
``V_p d_p C_p + conj(.)`` is ``2 Re(V_p) Re(d_p C_p) - 2 Im(V_p) Im(d_p C_p)``.

Error: the evaluation is backward stable in ``lam`` but its forward error grows with the
condition number of ``V`` (about ``cond(V) u ||.||``, u the unit round-off); :func:`spectrum`
returns None (the caller keeps the matrix exponential) when ``cond(V)`` exceeds
``max_condition`` or the exponential at the unit length ``1 / max|lam|`` differs from scipy's
``expm`` by more than ``check_tolerance`` -- a defective or nearly defective A.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np
import scipy.linalg

__all__ = ["Spectrum", "spectrum", "phi_functions"]

_SERIES_TERMS = 20          # |z| < 1: the remainder of the series is below 1 / 20! ~ 4e-19


def phi_functions(z: np.ndarray, k_max: int) -> list[np.ndarray]:
    """[phi_0(z), ..., phi_kmax(z)] elementwise for complex z (..., ).

    |z| >= 1: the recurrence from e^z (its cancellation costs at most a factor k! of the round-
    off there); |z| < 1: the power series, which has no cancellation."""
    z = np.asarray(z, complex)
    small = np.abs(z) < 1.0
    out = [np.exp(z)]
    zs = np.where(small, 1.0, z)          # no division by a small z
    for k in range(1, k_max + 1):
        out.append((out[-1] - 1.0 / factorial(k - 1)) / zs)
    if small.any():
        zz = z[small]
        for k in range(k_max + 1):
            acc = np.full(zz.shape, 1.0 / factorial(k + _SERIES_TERMS), complex)
            for j in range(_SERIES_TERMS - 1, -1, -1):
                acc = acc * zz + 1.0 / factorial(j + k)
            out[k][small] = acc
    return out


@dataclass(frozen=True)
class Spectrum:
    """Eigen-decomposition of a real diagonalisable matrix in real form.

    real    : (nr,) the real eigenvalues [1/s]
    pairs   : (np,) one of each complex-conjugate pair (Im > 0) [1/s]
    basis   : (nx, nr + 2 np) real [Re V_r, 2 Re V_p, -2 Im V_p]
    inverse : (nr + np, nx) complex: the rows of V^-1 of the real eigenvalues, then the pairs'
    condition : cond(V)
    """

    real: np.ndarray
    pairs: np.ndarray
    basis: np.ndarray
    inverse: np.ndarray
    condition: float

    @property
    def eigenvalues(self) -> np.ndarray:
        """(nr + np,) complex, in the order of ``inverse``'s rows."""
        return np.concatenate([self.real.astype(complex), self.pairs])

    def coefficients(self, b: np.ndarray) -> np.ndarray:
        """V^-1 B (nr + np, m) complex of B (nx, m)."""
        return self.inverse @ np.asarray(b, float)

    def weights(self, h: float, k_max: int) -> list[np.ndarray]:
        """[h^k phi_k(lam h)] (nr + np,) complex, k = 0 .. k_max."""
        return [h**k * p for k, p in enumerate(phi_functions(self.eigenvalues * h, k_max))]

    def apply(self, scaled: np.ndarray, rows: slice | np.ndarray = slice(None)) -> np.ndarray:
        """Re(V D C) (rows, m) real from ``scaled`` = D C (nr + np, m) complex, the diagonal
        weights already applied to the coefficients."""
        nr = self.real.size
        stacked = np.concatenate([scaled[:nr].real, scaled[nr:].real, scaled[nr:].imag])
        return self.basis[rows] @ stacked


def spectrum(a: np.ndarray, max_condition: float = 1e6, check_tolerance: float = 1e-10) -> Spectrum | None:
    """The real-form eigen-decomposition of A (nx, nx), or None when A is (nearly) defective
    (module docstring)."""
    a = np.asarray(a, float)
    nx = a.shape[0]
    if nx == 0 or not np.all(np.isfinite(a)):
        return None
    lam, v = scipy.linalg.eig(a)
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(v))):
        return None
    cond = float(np.linalg.cond(v))
    if not cond <= max_condition:
        return None
    is_real = lam.imag == 0.0
    upper = lam.imag > 0.0
    if 2 * int(upper.sum()) + int(is_real.sum()) != nx:   # pairs not returned as conjugates
        return None
    vinv = np.linalg.inv(v)
    basis = np.hstack([v[:, is_real].real, 2.0 * v[:, upper].real, -2.0 * v[:, upper].imag])
    spec = Spectrum(lam[is_real].real.copy(), lam[upper].copy(), np.ascontiguousarray(basis),
                    np.vstack([vinv[is_real], vinv[upper]]), cond)
    h = 1.0 / max(float(np.abs(lam).max()), np.finfo(float).tiny)
    ref = scipy.linalg.expm(a * h)
    (e,) = spec.weights(h, 0)
    got = spec.apply(e[:, None] * spec.coefficients(np.eye(nx)))
    if not np.linalg.norm(got - ref) <= check_tolerance * np.linalg.norm(ref):
        return None
    return spec
