"""Kernel functions of the doublet-lattice method and the kernel integrals.

Landahl's kernel functions K1 (planar) and K2 (non-planar) of the oscillatory subsonic
lifting-surface integral equation, in the form and sign convention of Rodden, Giesing & Kalman
1971 (steady values K1_0 = -1 - x0/R, K2_0), are built from Landahl's integrals::

    I1(u1, kappa) = int_{u1}^inf exp(-i kappa t) / (1 + t^2)^{3/2} dt
    I2(u1, kappa) = int_{u1}^inf exp(-i kappa t) / (1 + t^2)^{5/2} dt

evaluated with an exponential approximation 1 - u/sqrt(1 + u^2) ~ sum_n a_n exp(-p_n u):
Desmarais' 12 terms (1982; RTM 1998 and the quartic method, ``KernelApproximation.DESMARAIS``)
or Laschka's 11 terms (1963; Rodden et al. 1971 and the parabolic method,
``KernelApproximation.LASCHKA``).  Negative u1 follow exactly from I(0) and I(-u1).

The functions here are the plain reference; :mod:`simulator.aero.dlm` evaluates the same sums
in its fast path, with the approximation tables ``_DESMARAIS`` / ``_LASCHKA`` defined here
(carried by the spanwise schemes of :mod:`simulator.aero.dlm_weights`).

Units: x0 (streamwise distance receiving - sending point) and r1 (lateral distance) in metres,
omega/U in 1/m; u1, kappa and the integrals dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .options import KernelApproximation, check_option

__all__ = ["kernel_integrals", "kernel_functions"]


@dataclass(frozen=True)
class _ExpApprox:
    """Exponential approximation 1 - u/sqrt(1+u^2) ~ sum_n a_n exp(-p_n u), u >= 0.

    doubling: p_{n+1} = 2 p_n (the exponentials follow by squaring), else p_n = n p_1.
    """

    a: np.ndarray
    p: np.ndarray
    doubling: bool

    @property
    def p2(self) -> np.ndarray:
        return self.p ** 2


# Desmarais (1982), 12 terms, p_n = b 2^n (used by RTM 1998 and the quartic method)
_DESMARAIS = _ExpApprox(
    a=np.array([0.000319759140, -0.000055461471, 0.002726074362, 0.005749551566,
                0.031455895072, 0.106031126212, 0.406838011567, 0.798112357155,
                -0.417749229098, 0.077480713894, -0.012677284771, 0.001787032960]),
    p=0.009054814793 * 2.0 ** np.arange(1, 13), doubling=True)
# Laschka (1963), 11 terms, p_n = n c, c = 0.372 (Rodden et al. 1971, parabolic method)
_LASCHKA = _ExpApprox(
    a=np.array([0.24186198, -2.7918027, 24.991079, -111.59196, 271.43549, -305.75288,
                -41.183630, 545.98537, -644.78155, 328.72755, -64.279511]),
    p=0.372 * np.arange(1, 12), doubling=False)
_APPROX = {KernelApproximation.DESMARAIS: _DESMARAIS, KernelApproximation.LASCHKA: _LASCHKA}


# --------------------------------------------------------------------------------------------
# Kernel function pieces (plain, used by the tests and as the reference for the fast path)
# --------------------------------------------------------------------------------------------
def _exp_sums(u: np.ndarray, kappa: np.ndarray, ap: _ExpApprox):
    """S1 = sum a_n e^{-p_n u}/(p_n + i kappa), S2 = sum a_n e^{-p_n u}/(p_n + i kappa)^2."""
    u = np.asarray(u, dtype=float)[..., None]
    kap = np.asarray(kappa, dtype=float)[..., None]
    c = ap.a * np.exp(-ap.p * u)
    den = ap.p + 1j * kap
    return np.sum(c / den, axis=-1), np.sum(c / den ** 2, axis=-1)


def _integrals_nonneg(u, kappa, ap: _ExpApprox):
    u = np.asarray(u, dtype=float)
    kap = np.asarray(kappa, dtype=float)
    s1, s2 = _exp_sums(u, kap, ap)
    sq = np.sqrt(1.0 + u * u)
    f = 1.0 / (sq * (sq + u))          # 1 - u / sqrt(1 + u^2) without cancellation
    ph = np.exp(-1j * kap * u)
    i1 = (f - 1j * kap * s1) * ph
    i2 = ((2.0 + 1j * kap * u) * f - u / sq ** 3 - 1j * kap * s1
          + kap ** 2 * (u * s1 + s2)) * ph / 3.0
    return i1, i2


def kernel_integrals(u1, kappa,
                     approximation: KernelApproximation = KernelApproximation.DESMARAIS):
    """Landahl's integrals by an exponential approximation, any sign of u1.

    I1 = int_{u1}^inf exp(-i kappa t) / (1 + t^2)^{3/2} dt
    I2 = int_{u1}^inf exp(-i kappa t) / (1 + t^2)^{5/2} dt
    approximation: ``KernelApproximation.DESMARAIS`` (12 terms, RTM 1998) or
    ``KernelApproximation.LASCHKA`` (11 terms, Rodden 1971).
    For u1 < 0: I(u1) = 2 Re I(0) - conj(I(-u1)) (exact, the integrands' moduli are even).
    """
    ap = _APPROX[check_option(approximation, KernelApproximation, "approximation")]
    u1 = np.asarray(u1, dtype=float)
    kap = np.broadcast_to(np.asarray(kappa, dtype=float), u1.shape)
    i1, i2 = _integrals_nonneg(np.abs(u1), kap, ap)
    i10, i20 = _integrals_nonneg(np.zeros_like(u1), kap, ap)
    neg = u1 < 0.0
    i1 = np.where(neg, 2.0 * i10.real - np.conj(i1), i1)
    i2 = np.where(neg, 2.0 * i20.real - np.conj(i2), i2)
    return i1, i2


def kernel_functions(x0, r1, omega_over_u, mach,
                     approximation: KernelApproximation = KernelApproximation.DESMARAIS):
    """Landahl's kernel functions K1, K2 and their steady values K1_0, K2_0.

    x0 : streamwise distance receiving point - sending point [m]; r1: lateral distance [m]
    (> 0), omega_over_u: [1/m].  Sign convention of Rodden et al. 1971 (K1_0 = -1 - x0/R).
    """
    x0 = np.asarray(x0, dtype=float)
    r1 = np.asarray(r1, dtype=float)
    b2 = 1.0 - mach ** 2
    r = np.sqrt(x0 ** 2 + b2 * r1 ** 2)
    u1 = (mach * r - x0) / (b2 * r1)
    k1 = omega_over_u * r1
    i1, i2 = kernel_integrals(u1, k1, approximation)
    ph = np.exp(-1j * k1 * u1)
    sq = np.sqrt(1.0 + u1 ** 2)
    K1 = -i1 - ph * mach * r1 / (r * sq)
    K2 = (3.0 * i2 + 1j * k1 * ph * mach ** 2 * r1 ** 2 / (r ** 2 * sq)
          + ph * mach * r1 * (sq ** 2 * b2 * r1 ** 2 / r ** 2 + 2.0 + mach * r1 * u1 / r)
          / (r * sq ** 3))
    K10 = -1.0 - x0 / r
    K20 = 2.0 + x0 * (2.0 + b2 * r1 ** 2 / r ** 2) / r
    return K1, K2, K10, K20
