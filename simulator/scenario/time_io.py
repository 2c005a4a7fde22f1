"""The time-domain runs of a scenario: which cases are integrated at which speeds, for how long,
and with which inputs (an elevon doublet, a 1-cos gust), read and validated from the ``[time]``
table of a scenario file (:mod:`simulator.scenario.toml_io`).

Schema (every key optional; the defaults are :class:`TimeRuns`'s, the body-freedom-flutter
runs of ``flexwing run``)::

    [time]
    cases          = [...]            cases to integrate (names as [cases] run), no repeats
    onset_factors  = [0.95, 1.05]     speeds as multiples of each case's flutter onset in the
                                      scenario's stability sweep, each in [0.2, 5]
    speeds_m_s     = [25.0]           or explicit speeds, each in (0, 300) m/s (not both)
    duration_s     = 10.0             (0, 600] s
    frame_rate_hz  = 20.0             recorded frames per second, [1, 1000] Hz
    input_step_s   = 0.005            sampling of the inputs, held in between, [1e-4, 0.1] s,
                                      at most the frame interval
    [time.doublet]                    elevon doublet: +amplitude for a half period, then
      amplitude_deg = 1.0             -amplitude for a half period; [-20, 20] deg, trailing
      start_s       = 0.2             edge down positive; start in [0, duration)
      half_period_s = 0.25            (0, 10] s
    [time.gust]                       1-cos gust met at start_s (CS-25.341 shape)
      amplitude_m_s = 1.0             peak vertical velocity, up positive, [-30, 30] m/s
      gradient_m    = 5.0             gradient distance H (half the gust length), [0.5, 500] m
      start_s       = 0.2             [0, duration)

Without ``[time]`` a scenario has no time-domain runs; with it but without ``[time.doublet]``
and ``[time.gust]`` the runs take the default doublet.  Both inputs may be given (they add).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from simulator.stability.cases import Case
from simulator.timesim.gusts import one_minus_cosine

__all__ = ["Doublet", "Gust", "TimeRuns", "parse_time_runs"]

MAX_SPEED_M_S = 300.0
MAX_DURATION_S = 600.0


@dataclass(frozen=True)
class Doublet:
    """Elevon doublet: ``amplitude`` [rad] (trailing edge down positive) from ``start`` [s] for
    ``half_period`` [s], then ``-amplitude`` for as long, then zero."""

    amplitude: float = math.radians(1.0)
    start: float = 0.2
    half_period: float = 0.25

    def elevon(self, t: np.ndarray) -> np.ndarray:
        """Elevon perturbation [rad] at times ``t`` (k,) [s]."""
        s = np.asarray(t, dtype=float) - self.start
        return np.where((s >= 0) & (s < self.half_period), self.amplitude,
                        np.where((s >= self.half_period) & (s < 2 * self.half_period), -self.amplitude, 0.0))

    def switch_times(self) -> tuple[float, float, float]:
        """The three times [s] at which the elevon steps."""
        return self.start, self.start + self.half_period, self.start + 2 * self.half_period


@dataclass(frozen=True)
class Gust:
    """1-cos gust of peak ``amplitude`` [m/s] and gradient distance ``gradient`` [m] met at
    ``start`` [s] (:func:`simulator.timesim.gusts.one_minus_cosine`)."""

    amplitude: float = 1.0
    gradient: float = 5.0
    start: float = 0.2

    def velocity(self, t: np.ndarray, speed: float) -> np.ndarray:
        """Vertical gust velocity [m/s] at the foremost point of the lattice at times ``t``."""
        return one_minus_cosine(t, self.amplitude, self.gradient, speed, self.start)


@dataclass(frozen=True)
class TimeRuns:
    """The time-domain runs of a study.

    cases         : cases integrated
    onset_factors : speeds as multiples of each case's flutter onset (None: ``speeds``)
    speeds        : explicit speeds [m/s] (None: ``onset_factors``)
    duration      : s, from the trim at t = 0
    frame_rate    : Hz, frames recorded
    input_step    : s, the inputs are sampled every input_step and held in between
    doublet, gust : the inputs (None: not applied)
    """

    cases: tuple[Case, ...] = (Case.LINEAR_INTEGRATED, Case.NONLINEAR_INTEGRATED)
    onset_factors: tuple[float, ...] | None = (0.95, 1.05)
    speeds: tuple[float, ...] | None = None
    duration: float = 10.0
    frame_rate: float = 20.0
    input_step: float = 0.005
    doublet: Doublet | None = field(default_factory=Doublet)
    gust: Gust | None = None

    def __post_init__(self) -> None:
        if (self.onset_factors is None) == (self.speeds is None):
            raise ValueError("time runs: give either onset factors or speeds")
        if not self.cases or not all(isinstance(c, Case) for c in self.cases):
            raise TypeError(f"time runs: cases must be Case members, got {self.cases!r}")

    def times(self) -> np.ndarray:
        """Frame times [s]: 0, 1/frame_rate, ... up to the duration."""
        n = int(math.floor(self.duration * self.frame_rate + 1e-9))
        return np.arange(n + 1) / self.frame_rate

    def sample_times(self) -> np.ndarray:
        """Times [s] at which the inputs are sampled: every input step, every frame time and
        the doublet's switch times, up to the duration."""
        grid = np.arange(int(math.floor(self.duration / self.input_step + 1e-9)) + 1) * self.input_step
        extra = [self.times()] + ([np.array(self.doublet.switch_times())] if self.doublet else [])
        t = np.unique(np.round(np.concatenate([grid, *extra]), 12))
        return t[t <= self.duration + 1e-12]

    def inputs(self, t: np.ndarray, speed: float) -> np.ndarray:
        """(k, 3) elevon [rad], thrust [N], gust [m/s] perturbations at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((t.size, 3))
        if self.doublet is not None:
            out[:, 0] = self.doublet.elevon(t)
        if self.gust is not None:
            out[:, 2] = self.gust.velocity(t, speed)
        return out


def _list(r, value: Any, field: str, item, lo, hi, lo_in=True, hi_in=True) -> tuple:
    if not isinstance(value, list) or not value:
        raise r.fail(field, f"must be a non-empty list, got {value!r}")
    out = tuple(item(v, f"{field}[{i}]", lo, hi, lo_in, hi_in) for i, v in enumerate(value))
    if len(set(out)) != len(out):
        raise r.fail(field, f"lists a value twice: {value!r}")
    return out


def _doublet(r, table: dict, duration: float) -> Doublet:
    r.keys(table, {"amplitude_deg", "start_s", "half_period_s"}, "time.doublet")
    d = Doublet()
    return Doublet(
        math.radians(r.number(table.get("amplitude_deg", math.degrees(d.amplitude)), "time.doublet.amplitude_deg",
                              -20.0, 20.0)),
        r.number(table.get("start_s", d.start), "time.doublet.start_s", 0.0, duration, True, False),
        r.number(table.get("half_period_s", d.half_period), "time.doublet.half_period_s", 0.0, 10.0, False))


def _gust(r, table: dict, duration: float) -> Gust:
    r.keys(table, {"amplitude_m_s", "gradient_m", "start_s"}, "time.gust")
    g = Gust()
    return Gust(r.number(table.get("amplitude_m_s", g.amplitude), "time.gust.amplitude_m_s", -30.0, 30.0),
                r.number(table.get("gradient_m", g.gradient), "time.gust.gradient_m", 0.5, 500.0),
                r.number(table.get("start_s", g.start), "time.gust.start_s", 0.0, duration, True, False))


def parse_time_runs(r, table: Any, swept: tuple[Case, ...] | None) -> TimeRuns:
    """The :class:`TimeRuns` of a ``[time]`` table; ``r``: the scenario's reader (messages
    naming the file and field); ``swept``: the cases of the scenario's stability sweep (None:
    no sweep), which onset factors need."""
    r.keys(table, {"cases", "onset_factors", "speeds_m_s", "duration_s", "frame_rate_hz", "input_step_s",
                   "doublet", "gust"}, "time")
    d = TimeRuns()
    cases = d.cases
    if "cases" in table:
        raw = table["cases"]
        if not isinstance(raw, list) or not raw:
            raise r.fail("time.cases", f"must be a non-empty list of {', '.join(c.value for c in Case)}, got {raw!r}")
        cases = tuple(r.choice(v, f"time.cases[{i}]", Case) for i, v in enumerate(raw))
        if len(set(cases)) != len(cases):
            raise r.fail("time.cases", f"lists a case twice: {raw!r}")
    if "onset_factors" in table and "speeds_m_s" in table:
        raise r.fail("time.speeds_m_s", "give onset_factors or speeds_m_s, not both")
    factors, speeds = d.onset_factors, None
    if "speeds_m_s" in table:
        factors = None
        speeds = _list(r, table["speeds_m_s"], "time.speeds_m_s", r.number, 0.0, MAX_SPEED_M_S, False, False)
    elif "onset_factors" in table:
        factors = _list(r, table["onset_factors"], "time.onset_factors", r.number, 0.2, 5.0)
    if factors is not None:
        for i, c in enumerate(cases):
            if swept is None or c not in swept:
                raise r.fail(f"time.cases[{i}]", f"{c.value}: onset_factors place the runs relative to the "
                             "flutter onset of the stability sweep, which does not run this case (add it to "
                             "[cases] run, or give time.speeds_m_s)")
    duration = r.number(table.get("duration_s", d.duration), "time.duration_s", 0.0, MAX_DURATION_S, False)
    rate = r.number(table.get("frame_rate_hz", d.frame_rate), "time.frame_rate_hz", 1.0, 1000.0)
    step = r.number(table.get("input_step_s", d.input_step), "time.input_step_s", 1e-4, min(0.1, 1.0 / rate))
    doublet = _doublet(r, table["doublet"], duration) if "doublet" in table else None
    gust = _gust(r, table["gust"], duration) if "gust" in table else None
    if doublet is None and gust is None:
        doublet = Doublet()
        if doublet.start >= duration:
            raise r.fail("time.duration_s", f"{duration:g} s ends before the default doublet starts "
                         f"({doublet.start:g} s): give [time.doublet] or [time.gust]")
    return TimeRuns(cases, factors, speeds, duration, rate, step, doublet, gust)
