"""Integration of the linear time-domain model: sub-steps at every input breakpoint, exact
between them (:mod:`~simulator.timesim.discretisation`), so that any sequence of
communication steps gives the same trajectory at the shared points (to rounding).

The stored state is the left limit ``x(t-)`` at the current time: an input sampled at t (a
co-simulation input set before the next step) makes the state jump there when the integration
next leaves t, and the outputs at t are those of the right limit ``x(t+)`` with the inputs as
they are now.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .blas_threads import single_blas_thread
from .discretisation import Propagator
from .inputs import Hold, SampledInputs
from .model import SOURCES, TimeModel

__all__ = ["SimulationDiverged", "SimulationState", "Simulation", "simulate", "check_finite"]


class SimulationDiverged(ArithmeticError):
    """The state left the floating-point range (the message names the time): the motion grew
    without bound, or the integration failed; no state is returned."""


def check_finite(x: np.ndarray, t_from: float, t_to: float) -> None:
    """Raise :class:`SimulationDiverged` when the state ``x`` reached at ``t_to`` [s] from
    ``t_from`` has a non-finite entry."""
    if not np.isfinite(x).all():
        raise SimulationDiverged(f"the state is no longer finite between t = {t_from:.6g} s and "
                                 f"{t_to:.6g} s: the motion diverged beyond the floating-point range")


@dataclass(frozen=True)
class SimulationState:
    """Everything the integration depends on: time [s], state x(t-) (nx,), input samples."""

    time: float
    x: np.ndarray
    inputs: SampledInputs


class Simulation:
    """The model integrated from ``start_time`` [s] and the initial state ``x0`` (nx,)
    (zeros: the trim).  Inputs are perturbations from the trim: elevon [rad], thrust [N],
    vertical gust velocity [m/s] at the foremost point of the lattice (up positive)."""

    def __init__(self, model: TimeModel, hold: Hold = Hold.ZERO_ORDER, start_time: float = 0.0,
                 x0: np.ndarray | None = None):
        self.model = model
        self.propagator = Propagator(model.system)
        nx = model.system.n_states
        self.time = float(start_time)
        self.x = np.zeros(nx) if x0 is None else np.array(x0, dtype=float).reshape(nx)
        self.inputs = SampledInputs(len(SOURCES), hold)
        self.inputs.set(self.time, np.zeros(len(SOURCES)))
        self._max_delay = float(model.channels.delay.max())

    def set_inputs(self, elevon: float, thrust: float, gust: float) -> None:
        """Inputs from the current time on (held until the next call).  Under a zero-order hold
        an unchanged value adds no sample (and so no breakpoint)."""
        values = np.array([elevon, thrust, gust], dtype=float)
        last = self.inputs.values[-1] if self.inputs.times.size else None
        if (self.inputs.hold is Hold.ZERO_ORDER and last is not None and self.inputs.times[-1] < self.time
                and np.array_equal(values, last)):
            return
        self.inputs.set(self.time, values)

    def _jump(self, t: float) -> np.ndarray:
        ch = self.model.channels
        u1, r1 = self.inputs.channel_values(t, ch)
        u0, r0 = self.inputs.channel_values(t, ch, left=True)
        return self.propagator.jump(u1 - u0, r1 - r0)

    def advance(self, t_end: float) -> None:
        """Integrate to ``t_end`` >= the current time."""
        if not (np.isfinite(t_end) and t_end >= self.time):
            raise ValueError(f"advance to t = {t_end!r} s from t = {self.time!r} s: must not go back")
        if t_end == self.time:
            return
        ch = self.model.channels
        points = np.concatenate([[self.time], self.inputs.breakpoints(self.time, t_end, ch), [t_end]])
        x = self.x
        with single_blas_thread():
            for a, b in zip(points[:-1], points[1:]):
                x = x + self._jump(a)
                u, r = self.inputs.channel_values(a, ch)
                x = self.propagator.advance(x, b - a, u, r)
        check_finite(x, self.time, t_end)
        self.x = x
        self.time = float(t_end)
        self.inputs.forget_before(self.time - self._max_delay)

    def outputs(self) -> np.ndarray:
        """(ny,) outputs at the current time (right limit)."""
        u, r = self.inputs.channel_values(self.time, self.model.channels)
        return self.model.outputs(self.x + self._jump(self.time), u, r)

    def state(self) -> np.ndarray:
        """(nx,) x(t+) at the current time."""
        return self.x + self._jump(self.time)

    def snapshot(self) -> SimulationState:
        return SimulationState(self.time, self.x.copy(), self.inputs.copy())

    def restore(self, s: SimulationState) -> None:
        self.time, self.x, self.inputs = s.time, s.x.copy(), s.inputs.copy()


def simulate(model: TimeModel, times, inputs=None, hold: Hold = Hold.FIRST_ORDER,
             x0: np.ndarray | None = None) -> np.ndarray:
    """Outputs (nt, ny) at ``times`` (nt,) [s], ascending, with input samples ``inputs``
    (nt, 3) (elevon [rad], thrust [N], gust [m/s]) at those times (None: no input), held by
    ``hold``; the state starts at ``x0`` at times[0]."""
    t = np.asarray(times, dtype=float)
    u = np.zeros((t.size, len(SOURCES))) if inputs is None else np.asarray(inputs, dtype=float)
    if u.shape != (t.size, len(SOURCES)):
        raise ValueError(f"inputs must be ({t.size}, {len(SOURCES)}), got {u.shape}")
    sim = Simulation(model, hold, float(t[0]), x0)
    sim.inputs = SampledInputs(len(SOURCES), hold, t, u)
    out = np.empty((t.size, model.Cx.shape[0]))
    for i, ti in enumerate(t):
        sim.advance(float(ti))
        out[i] = sim.outputs()
    return out
