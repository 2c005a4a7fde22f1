"""Spanwise quadrature weights of the doublet-lattice kernel along a doublet line.

On the doublet line of a sending box (half width e in the y-z plane, local frame
(xbar, ybar, zbar) of the sending box) the kernel numerator P(eta) is interpolated by a
polynomial through the method's points and integrated exactly against the denominators Q and
Q^2, Q = (ybar - eta)^2 + zbar^2:

* ``KernelMethod.QUARTIC``: eta = e (-1, -1/2, 0, 1/2, 1) (Rodden, Taylor & McIntosh 1998,
  with Desmarais' kernel-integral approximation);
* ``KernelMethod.PARABOLIC``: eta = e (-1, 0, 1) (Rodden, Giesing & Kalman 1971, with
  Laschka's approximation; see :mod:`simulator.aero.dlm_kernel`).

The weights G1, G2 (the exact integrals of the Lagrange basis polynomials against 1/Q and
1/Q^2, ``int P/Q = sum_m G1_m P(eta_m)``) depend on the geometry only, so
:mod:`simulator.aero.dlm` computes them once per lattice and Mach number: in closed form near
the sending box (:func:`line_integrals`: RTM's F, L and epsilon functions, written as
recurrences of the moment integrals), and by 12-point Gauss-Legendre quadrature of the same
exact integrals away from it (where the closed forms lose digits by cancellation).  Planar
pairs use the finite-part value of the planar integral and get G2 = 0.

Units: y, z, e in metres; G1 in 1/m, G2 in 1/m^3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dlm_kernel import _DESMARAIS, _LASCHKA, _ExpApprox
from .options import KernelMethod, check_option

__all__ = ["line_integrals", "kernel_weights", "quartic_weights"]


@dataclass(frozen=True)
class _Scheme:
    """Spanwise interpolation of the kernel numerator along the doublet line."""

    t: np.ndarray            # points eta / e
    vinv: np.ndarray         # coef_j = sum_m vinv[j, m] P_m  (P = sum_j coef_j (eta/e)^j)
    gauss_wl: np.ndarray     # (12, npts) Gauss weight x Lagrange basis at the Gauss points
    approx: _ExpApprox

    @property
    def npts(self) -> int:
        return self.t.size


def _scheme(t, approx) -> _Scheme:
    t = np.asarray(t, dtype=float)
    vinv = np.linalg.inv(np.vander(t, t.size, increasing=True))
    gt, gw = np.polynomial.legendre.leggauss(12)
    wl = gw[:, None] * (np.vander(gt, t.size, increasing=True) @ vinv)
    return _Scheme(t, vinv, wl, approx)


# RTM 1998 quartic (5 points, Desmarais); Rodden et al. 1971 parabolic (3 points, Laschka)
_SCHEMES = {
    KernelMethod.QUARTIC: _scheme([-1.0, -0.5, 0.0, 0.5, 1.0], _DESMARAIS),
    KernelMethod.PARABOLIC: _scheme([-1.0, 0.0, 1.0], _LASCHKA),
}
_FAR = 2.0                 # pole distance / e beyond which the weights come from Gauss


# --------------------------------------------------------------------------------------------
# Quadrature weights of the quartic approximation
# --------------------------------------------------------------------------------------------
def line_integrals(y, z, e, planar):
    """Moment integrals over the doublet line, closed form (near field).

    I_n = int_{-e}^{e} eta^n / Q d eta,  J_n = int_{-e}^{e} eta^n / Q^2 d eta,  n = 0..4,
    Q = (y - eta)^2 + z^2.  Planar pairs use the finite-part value F = 2e/(y^2 - e^2) of I_0
    (RTM 1998) and get J = 0.  Returns ``I (p, 5), J (p, 5)``.
    """
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    e = np.asarray(e, dtype=float)
    planar = np.asarray(planar, dtype=bool)
    az = np.abs(z)
    y2z2 = y * y + z * z
    g = y2z2 - e * e
    qp = (y - e) ** 2 + z * z          # Q at eta = +e
    qm = (y + e) ** 2 + z * z          # Q at eta = -e
    lg = np.log(qp / qm)
    with np.errstate(divide="ignore", invalid="ignore"):
        f_planar = 2.0 * e / (y * y - e * e)
        f_np = np.arctan2(2.0 * e * az, g) / az
    F = np.where(planar, f_planar, f_np)
    I = np.empty(y.shape + (5,))
    I[..., 0] = F
    I[..., 1] = 0.5 * lg + y * F
    mom = (2.0 * e, 0.0, 2.0 * e ** 3 / 3.0)
    for n in (2, 3, 4):
        I[..., n] = mom[n - 2] + 2.0 * y * I[..., n - 1] - y2z2 * I[..., n - 2]
    J = np.zeros(y.shape + (5,))
    npl = ~planar
    with np.errstate(divide="ignore", invalid="ignore"):
        if np.any(npl):
            J[npl] = _nonplanar_moments(y[npl], z[npl], e[npl], az[npl], g[npl], qp[npl],
                                        qm[npl], F[npl], I[npl])
    return I, J


def _nonplanar_moments(yy, zz, ee, az_, g_, qp_, qm_, F_, In):
    """J_0 ... J_4 of non-planar pairs (see :func:`line_integrals`)."""
    y2z2_ = yy * yy + zz * zz
    ratio = 2.0 * ee * az_ / g_            # may be inf for g == 0
    near_circle = np.abs(g_) <= 0.1 * 2.0 * ee * az_     # |1/ratio| <= 0.1
    j0 = np.empty_like(yy)
    # close to the circle y^2 + z^2 = e^2: the direct form
    nc = near_circle
    j0[nc] = (F_[nc] + (ee[nc] + yy[nc]) / qm_[nc] + (ee[nc] - yy[nc]) / qp_[nc]) / (
        2.0 * zz[nc] ** 2)
    # elsewhere: the z^2 factor cancelled analytically, epsilon from its series when small
    o = ~nc
    r = ratio[o]
    eps = np.empty_like(r)
    small = np.abs(r) <= 0.3
    rs = r[small]
    series = np.zeros_like(rs)
    for n in range(14, 1, -1):
        series = series * rs * rs + (-1.0) ** n / (2.0 * n - 1.0)
    eps[small] = 4.0 * ee[o][small] ** 4 / g_[o][small] ** 2 * series
    rb = r[~small]
    eps[~small] = ee[o][~small] ** 2 / zz[o][~small] ** 2 * (1.0 - np.arctan(rb) / rb)
    s_ = y2z2_[o] + ee[o] ** 2
    j0[o] = (2.0 * ee[o] * s_ / (g_[o] * qp_[o] * qm_[o]) - eps / (ee[o] * g_[o])
             + np.where(g_[o] < 0.0, np.pi / (2.0 * az_[o] ** 3), 0.0))
    Jn = np.empty(yy.shape + (5,))
    Jn[:, 0] = j0
    Jn[:, 1] = -2.0 * ee * yy / (qp_ * qm_) + yy * j0
    for n in (2, 3, 4):
        Jn[:, n] = In[:, n - 2] + 2.0 * yy * Jn[:, n - 1] - y2z2_ * Jn[:, n - 2]
    return Jn


def kernel_weights(y, z, e, planar, method: KernelMethod = KernelMethod.QUARTIC):
    """Quadrature weights (p, npts) of the kernel points along the doublet line.

    ``int P(eta)/Q = sum_m G1_m P(eta_m)`` and ``int P(eta)/Q^2 = sum_m G2_m P(eta_m)`` for the
    polynomial interpolant of P through the method's points (QUARTIC: eta = e (-1, -1/2, 0,
    1/2, 1); PARABOLIC: e (-1, 0, 1)), Q = (y - eta)^2 + z^2.  Near field in closed form
    (:func:`line_integrals`), far field (pole farther than 2 e from the line) by 12-point
    Gauss-Legendre quadrature of the same integrals.  Returns ``G1, G2`` (G2 = 0 for planar).
    """
    sc = _SCHEMES[check_option(method, KernelMethod, "method")]
    npts = sc.npts
    y = np.asarray(y, dtype=float).ravel()
    z = np.asarray(z, dtype=float).ravel()
    e = np.asarray(e, dtype=float).ravel()
    planar = np.asarray(planar, dtype=bool).ravel()
    dist2 = np.maximum(np.abs(y) - e, 0.0) ** 2 + z * z
    far = dist2 > (_FAR * e) ** 2
    G1 = np.empty((y.size, npts))
    G2 = np.zeros((y.size, npts))
    all_planar = bool(planar.all())
    if np.any(far):
        gt = np.polynomial.legendre.leggauss(12)[0]
        yf, zf, ef = y[far], z[far], e[far]
        inv_q = (yf[:, None] - ef[:, None] * gt[None, :]) ** 2
        inv_q += (zf * zf)[:, None]
        np.reciprocal(inv_q, out=inv_q)
        G1[far] = ef[:, None] * (inv_q @ sc.gauss_wl)
        if not all_planar:
            g2 = ef[:, None] * ((inv_q * inv_q) @ sc.gauss_wl)
            G2[far] = np.where(planar[far][:, None], 0.0, g2)
    near = ~far
    if np.any(near):
        I, J = line_integrals(y[near], z[near], e[near], planar[near])
        scale = e[near][:, None] ** np.arange(npts)[None, :]      # e^n
        G1[near] = (I[:, :npts] / scale) @ sc.vinv
        G2[near] = (J[:, :npts] / scale) @ sc.vinv
    return G1, G2


def quartic_weights(y, z, e, planar):
    """:func:`kernel_weights` of the RTM 1998 quartic (points e (-1, -1/2, 0, 1/2, 1))."""
    return kernel_weights(y, z, e, planar, KernelMethod.QUARTIC)
