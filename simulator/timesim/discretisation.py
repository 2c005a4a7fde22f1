"""Exact discretisation of a linear time-invariant system driven by piecewise-linear inputs.

The aeroelastic state space of :mod:`simulator.stability.state_space` is driven by the
inputs *and their first two derivatives*::

    x' = A x + B0 u + B1 u' + B2 u''                      x (nx,), u (nu,)

Between two breakpoints of the input, ``u(a + s) = u_a + r s`` (slope r, s in [0, h]), so
``u'' = 0`` and the solution is, exactly (the matrix exponential of the augmented system
``[x; u; r]' = [[A, B0, B1], [0, 0, I], [0, 0, 0]] [x; u; r]``)::

    x(a + h) = Phi(h) x(a) + Gu(h) u_a + Gr(h) r

At a breakpoint where the input jumps by ``du`` and its slope by ``dr`` (u' holds a Dirac of
weight du, u'' a Dirac of weight dr and a doublet of weight du), the state jumps by::

    x(e+) - x(e-) = (B1 + A B2) du + B2 dr

(the doublet's response is ``B2 du delta(t) + A e^{At} B2 du``: its regular part starts at
``A B2 du``).  A zero-order hold (``r = 0``) and a first-order hold are both exact, for any
length h of the interval: splitting an interval at points where the input has no breakpoint
changes nothing but the rounding.  Error control: there is no truncation error; the only
errors are those of the matrix functions (from the eigen-decomposition, forward error about
the condition number of the eigenvectors times the unit round-off; else scipy's scaling-and-
squaring Pade approximant, backward error at the level of the unit round-off times
``||A h||``) and the round-off of the products, both checked by the tests (one long interval
against many short ones).

The matrices are computed once per interval length and kept (``Propagator``): a co-simulation
with a fixed communication step and fixed input delays uses only a handful of lengths.  When A is
diagonalisable with well-conditioned eigenvectors, a new length costs scalar functions of the
eigenvalues and one real matrix product (:mod:`~simulator.timesim.spectral`, ``Phi = e^{Ah}``,
``Gu = h phi1(Ah) B0``, ``Gr = h phi1(Ah) B1 + h^2 phi2(Ah) B0``) instead of the exponential of the
augmented matrix, so communication steps that split the integration step into many different
lengths stay cheap.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .spectral import spectrum

__all__ = ["DerivativeInputSystem", "Propagator"]


@dataclass(frozen=True)
class DerivativeInputSystem:
    """``x' = A x + B0 u + B1 u' + B2 u''``.

    A  : (nx, nx) 1/s
    B0 : (nx, nu) state-rate per unit input;  B1: (nx, nu) per unit input rate [s];
    B2 : (nx, nu) per unit input acceleration [s^2]
    """

    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    B2: np.ndarray

    def __post_init__(self) -> None:
        nx = self.A.shape[0]
        if self.A.shape != (nx, nx):
            raise ValueError(f"A must be square, got {self.A.shape}")
        for name in ("B0", "B1", "B2"):
            b = getattr(self, name)
            if b.ndim != 2 or b.shape != self.B0.shape or b.shape[0] != nx:
                raise ValueError(f"{name} must be ({nx}, nu) like B0, got {b.shape}")
        for name in ("A", "B0", "B1", "B2"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"{name} has non-finite entries")

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.B0.shape[1])

    def jump_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(J_u, J_r) (nx, nu): the state jump per unit input jump and per unit slope jump."""
        return self.B1 + self.A @ self.B2, self.B2

    def rate(self, x: np.ndarray, u: np.ndarray, r: np.ndarray) -> np.ndarray:
        """x' (nx,) between breakpoints (input u, slope r)."""
        return self.A @ x + self.B0 @ u + self.B1 @ r


class Propagator:
    """The exact transition over intervals of any length h [s] (module docstring), with the
    matrices of the ``max_cached`` most recently used lengths kept."""

    def __init__(self, system: DerivativeInputSystem, max_cached: int = 64):
        self.system = system
        self.jump_u, self.jump_r = system.jump_matrices()
        self._cache: OrderedDict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = OrderedDict()
        self._max = int(max_cached)
        nx, nu = system.n_states, system.n_inputs
        aug = np.zeros((nx + 2 * nu, nx + 2 * nu))
        aug[:nx, :nx] = system.A
        aug[:nx, nx:nx + nu] = system.B0
        aug[:nx, nx + nu:] = system.B1
        aug[nx:nx + nu, nx + nu:] = np.eye(nu)
        self._aug = aug
        # the eigen-decomposition of A, or None (then the augmented matrix exponential)
        self.spectrum = spectrum(system.A)
        if self.spectrum is not None:
            c = self.spectrum.coefficients(np.hstack([np.eye(nx), system.B0, system.B1]))
            self._coef = (c[:, :nx], c[:, nx:nx + nu], c[:, nx + nu:])

    def compute(self, h: float, rows: slice | np.ndarray = slice(None),
                weights: list[np.ndarray] | None = None) -> np.ndarray:
        """[Phi, Gu, Gr] (rows, nx + 2 nu) for the length h >= 0, not cached; ``weights``: the
        spectrum's weights at h if already evaluated (at least k = 0 .. 2)."""
        nx = self.system.n_states
        if self.spectrum is None:
            return scipy.linalg.expm(self._aug * h)[:nx][rows]
        e, p1, p2 = (self.spectrum.weights(h, 2) if weights is None else weights)[:3]
        ci, c0, c1 = self._coef
        scaled = np.hstack([e[:, None] * ci, p1[:, None] * c0, p1[:, None] * c1 + p2[:, None] * c0])
        return self.spectrum.apply(scaled, rows)

    def matrices(self, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Phi (nx, nx), Gu (nx, nu), Gr (nx, nu)) over an interval of length h >= 0."""
        key = float(h)
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        if not (np.isfinite(key) and key >= 0.0):
            raise ValueError(f"interval length {h!r} s must be finite and non-negative")
        nx, nu = self.system.n_states, self.system.n_inputs
        e = self.compute(key)
        out = (e[:, :nx].copy(), e[:, nx:nx + nu].copy(), e[:, nx + nu:].copy())
        self._cache[key] = out
        if len(self._cache) > self._max:
            self._cache.popitem(last=False)
        return out

    def advance(self, x: np.ndarray, h: float, u: np.ndarray, r: np.ndarray) -> np.ndarray:
        """x(a + h) from x(a) with the input u(a + s) = u + r s."""
        phi, gu, gr = self.matrices(h)
        return phi @ x + gu @ u + gr @ r

    def jump(self, du: np.ndarray, dr: np.ndarray) -> np.ndarray:
        """State jump (nx,) at a breakpoint with input jump du and slope jump dr."""
        return self.jump_u @ du + self.jump_r @ dr
