"""Modes of a sampled free response by the matrix pencil method (Hua & Sarkar 1990).

A free response sampled at ``t_k = k dt`` is modelled as a sum of damped exponentials::

    y_k = sum_i a_i z_i^k,        z_i = exp(s_i dt),   s_i = sigma_i + i omega_i

With the Hankel matrix ``Y[i, j] = y_{i+j}`` of ``N - L`` rows and ``L + 1`` columns
(pencil parameter ``N/3 <= L <= N/2``), its singular value decomposition ``Y = U S V^H`` and the
``M`` right singular vectors kept, ``V1`` (all rows but the last) and ``V2`` (all rows but the
first), the poles ``z_i`` are the eigenvalues of ``V1^+ V2`` (the total-least-squares pencil of
Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990; Sarkar & Pereira, IEEE Antennas Propag. Mag.
37(1), 1995).  The model order ``M`` is the number of singular values above ``rtol`` times the
largest (the noise floor of the data: about its relative noise level).  The amplitudes ``a_i``
are the linear least-squares fit of the samples to the poles.

The *dominant* mode is the one of largest energy in the record, ``|a_i|^2 sum_k |z_i|^(2k)``;
a complex-conjugate pair (a real signal) counts as one mode, reported by its member with
``omega > 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Mode", "matrix_pencil", "dominant_mode"]


@dataclass(frozen=True)
class Mode:
    """One identified mode.

    growth_rate  : 1/s, sigma (> 0: growing)
    frequency_hz : Hz, damped frequency omega / 2 pi (>= 0)
    amplitude    : complex amplitude a at the first sample (signal units)
    energy       : sum over the record of |a z^k|^2 (signal units squared)
    """

    growth_rate: float
    frequency_hz: float
    amplitude: complex
    energy: float

    @property
    def pole(self) -> complex:
        """s = sigma + i omega [1/s]."""
        return complex(self.growth_rate, 2.0 * np.pi * self.frequency_hz)

    @property
    def damping_ratio(self) -> float:
        """-sigma / |s| (negative when growing)."""
        return float(-self.growth_rate / abs(self.pole)) if self.pole != 0 else 0.0


def matrix_pencil(y, dt: float, *, rtol: float = 1e-7, max_order: int | None = None,
                  pencil: float = 1.0 / 3.0) -> tuple[Mode, ...]:
    """The modes of the samples ``y`` (N,) taken every ``dt`` [s] (module docstring), sorted by
    energy, largest first.  ``rtol``: singular values below ``rtol`` times the largest are
    noise; ``max_order``: at most this many poles (None: no bound beyond the pencil's);
    ``pencil``: L / N, between 1/3 and 1/2."""
    y = np.asarray(y, dtype=float).ravel()
    n = y.size
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f"matrix pencil: dt = {dt!r} s must be positive")
    if n < 8 or not np.all(np.isfinite(y)):
        raise ValueError(f"matrix pencil: need at least 8 finite samples, got {n}"
                         + ("" if np.all(np.isfinite(y)) else " with non-finite values"))
    if not 1.0 / 3.0 - 1e-12 <= pencil <= 0.5 + 1e-12:
        raise ValueError(f"matrix pencil: pencil = {pencil} outside [1/3, 1/2]")
    if not 0.0 < rtol < 1.0:
        raise ValueError(f"matrix pencil: rtol = {rtol} outside (0, 1)")
    big = float(np.max(np.abs(y)))
    if big == 0.0:
        raise ValueError("matrix pencil: the signal is zero")
    ell = int(round(pencil * n))
    rows = n - ell
    hankel = y[np.arange(rows)[:, None] + np.arange(ell + 1)[None, :]] / big
    _, sv, vh = np.linalg.svd(hankel, full_matrices=False)
    order = int(np.sum(sv > rtol * sv[0]))
    if max_order is not None:
        order = min(order, int(max_order))
    order = max(order, 1)
    v = vh[:order].conj().T                                   # (L + 1, M)
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    z = z[np.abs(z) > 0.0]
    powers = z[None, :] ** np.arange(n)[:, None]              # (N, M)
    amp = np.linalg.lstsq(powers, y.astype(complex), rcond=None)[0]
    s = np.log(z) / dt
    energy = np.abs(amp) ** 2 * np.sum(np.abs(powers) ** 2, axis=0)
    modes = []
    for si, ai, ei in zip(s, amp, energy):
        if si.imag < 0.0 and np.any(np.abs(s - si.conjugate()) <= 1e-9 * max(abs(si), 1e-300)):
            continue                                          # the lower member of a pair
        pair = 2.0 if si.imag > 0.0 else 1.0
        modes.append(Mode(float(si.real), float(abs(si.imag)) / (2.0 * np.pi), complex(ai), float(pair * ei)))
    return tuple(sorted(modes, key=lambda m: -m.energy))


def dominant_mode(y, dt: float, **options) -> Mode:
    """The mode of largest energy of the samples ``y`` (N,) every ``dt`` [s]
    (:func:`matrix_pencil` with ``options``)."""
    return matrix_pencil(y, dt, **options)[0]
