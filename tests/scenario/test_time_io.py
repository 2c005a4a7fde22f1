"""The time-domain runs of scenario files: the shipped scenarios parse to the runs they state,
the inputs are the doublet and the 1-cos gust of their definitions, and every bad value is
refused with one message naming the file, the field and the allowed range.

Reference: the schema in simulator/scenario/time_io.py; the 1-cos gust of CS-25.341
(``w = U/2 (1 - cos(pi s / H))`` over ``0 <= s <= 2 H``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from simulator.scenario import ScenarioError, load_scenario, parse_scenario
from simulator.scenario.time_io import Doublet, Gust, TimeRuns
from simulator.stability.cases import Case

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

GOOD = """\
schema_version = 1
name = "runs"
[speeds]
min_m_s = 20.0
max_m_s = 40.0
count = 5
[cases]
run = ["linear_elastic", "linear_integrated"]
[time]
cases = ["linear_integrated"]
onset_factors = [0.9, 1.1]
duration_s = 3.0
frame_rate_hz = 25.0
input_step_s = 0.004
[time.doublet]
amplitude_deg = 2.0
start_s = 0.5
half_period_s = 0.3
[time.gust]
amplitude_m_s = -2.0
gradient_m = 10.0
start_s = 1.0
"""

EXPLICIT = """\
schema_version = 1
name = "explicit"
[time]
cases = ["nonlinear_integrated"]
speeds_m_s = [22.0, 26.0]
duration_s = 2.0
"""


def edit(pattern: str, replacement: str, text: str = GOOD) -> str:
    out, n = re.subn(pattern, replacement, text, count=1, flags=re.M)
    assert n == 1, pattern
    return out


def test_good_file():
    s = parse_scenario(GOOD, "good.toml")
    t = s.time
    assert s.sweep and t.cases == (Case.LINEAR_INTEGRATED,) and t.onset_factors == (0.9, 1.1) and t.speeds is None
    assert (t.duration, t.frame_rate, t.input_step) == (3.0, 25.0, 0.004)
    assert t.doublet == Doublet(math.radians(2.0), 0.5, 0.3)
    assert t.gust == Gust(-2.0, 10.0, 1.0)


def test_explicit_speeds_without_sweep():
    """A scenario with [time] and neither [speeds] nor [cases] runs no stability sweep; with
    neither input table the runs take the default doublet."""
    s = parse_scenario(EXPLICIT, "e.toml")
    assert not s.sweep and s.time.speeds == (22.0, 26.0) and s.time.onset_factors is None
    assert s.time.doublet == Doublet() and s.time.gust is None


def test_no_time_table_no_runs():
    assert parse_scenario('schema_version = 1\nname = "x"\n', "x.toml").time is None


def test_shipped_bff_study_is_the_default_job():
    """``flexwing run`` without a scenario runs the default TimeRuns; the shipped BFF study
    states the same."""
    s = load_scenario(SCENARIOS / "bff_study.toml")
    assert s.sweep and s.time == TimeRuns()


@pytest.mark.parametrize("name, cases, speeds, doublet, gust", [
    ("gust_encounter.toml", (Case.LINEAR_INTEGRATED, Case.NONLINEAR_INTEGRATED), (25.0,), False, True),
    ("elevon_doublet.toml", (Case.LINEAR_INTEGRATED, Case.NONLINEAR_INTEGRATED), (25.0,), True, False),
    ("elastic_flutter.toml", (Case.LINEAR_ELASTIC,), None, True, False),
])
def test_shipped_time_scenarios(name, cases, speeds, doublet, gust):
    s = load_scenario(SCENARIOS / name)
    assert s.time.cases == cases and s.time.speeds == speeds
    assert (s.time.doublet is not None, s.time.gust is not None) == (doublet, gust)
    assert s.sweep == (speeds is None) and s.description


def test_inputs():
    """The doublet steps +A, -A at its switch times (they are sample times, so the held
    samples reproduce it exactly); the gust is the 1-cos shape; both add."""
    t = parse_scenario(GOOD, "good.toml").time
    samples = t.sample_times()
    assert samples[0] == 0.0 and samples[-1] == pytest.approx(3.0) and np.all(np.diff(samples) > 0)
    for s in (0.5, 0.8, 1.1):
        assert np.min(np.abs(samples - s)) < 1e-12
    assert set(np.round(t.times(), 9)) <= set(np.round(samples, 9)) and t.times().size == 76
    u = t.inputs(np.array([0.49, 0.5, 0.79, 0.8, 1.09, 1.1]), speed=20.0)
    a = math.radians(2.0)
    np.testing.assert_array_equal(u[:, 0], [0.0, a, a, -a, -a, 0.0])
    np.testing.assert_array_equal(u[:, 1], 0.0)
    # the gust: distance s = V (t - 1) into it, H = 10 m: peak -2 m/s at s = H (t = 1.5 s)
    g = t.inputs(np.array([0.99, 1.25, 1.5, 2.0, 2.01]), speed=20.0)[:, 2]
    np.testing.assert_allclose(g, [0.0, -1.0, -2.0, 0.0, 0.0], atol=1e-12)


BAD = {
    "unknown key": (edit(r"^duration_s", "duration_min"), "time.duration_min: unknown key"),
    "case name": (edit(r'^cases = \["linear_integrated"\]', 'cases = ["rigid"]'),
                  "time.cases[0]: must be one of linear_elastic"),
    "case twice": (edit(r'^cases = \["linear_integrated"\]', 'cases = ["linear_integrated", "linear_integrated"]'),
                   "time.cases: lists a case twice"),
    "case not swept": (edit(r'^cases = \["linear_integrated"\]', 'cases = ["nonlinear_integrated"]'),
                       "time.cases[0]: nonlinear_integrated: onset_factors place the runs relative to the flutter "
                       "onset of the stability sweep"),
    "both placements": (edit(r"^onset_factors = .*$", "onset_factors = [1.0]\nspeeds_m_s = [20.0]"),
                        "time.speeds_m_s: give onset_factors or speeds_m_s, not both"),
    "factor": (edit(r"\[0.9, 1.1\]", "[0.9, 6.0]"), "time.onset_factors[1]: 6.0 is outside the allowed range [0.2, 5]"),
    "factors empty": (edit(r"\[0.9, 1.1\]", "[]"), "time.onset_factors: must be a non-empty list"),
    "speed": (edit(r"^onset_factors = .*$", "speeds_m_s = [20.0, 350.0]"),
              "time.speeds_m_s[1]: 350.0 is outside the allowed range (0, 300)"),
    "duration": (edit(r"duration_s = 3.0", "duration_s = 0.0"),
                 "time.duration_s: 0.0 is outside the allowed range (0, 600]"),
    "frame rate": (edit(r"frame_rate_hz = 25.0", "frame_rate_hz = 5000.0"),
                   "time.frame_rate_hz: 5000.0 is outside the allowed range [1, 1000]"),
    "input step above frame interval": (edit(r"input_step_s = 0.004", "input_step_s = 0.05"),
                                        "time.input_step_s: 0.05 is outside the allowed range [0.0001, 0.04]"),
    "doublet amplitude": (edit(r"amplitude_deg = 2.0", "amplitude_deg = 25.0"),
                          "time.doublet.amplitude_deg: 25.0 is outside the allowed range [-20, 20]"),
    "doublet start": (edit(r"start_s = 0.5", "start_s = 3.0"),
                      "time.doublet.start_s: 3.0 is outside the allowed range [0, 3)"),
    "doublet period": (edit(r"half_period_s = 0.3", "half_period_s = 0"),
                       "time.doublet.half_period_s: 0.0 is outside the allowed range (0, 10]"),
    "doublet key": (edit(r"half_period_s", "period_s"), "time.doublet.period_s: unknown key"),
    "gust amplitude": (edit(r"amplitude_m_s = -2.0", "amplitude_m_s = 40.0"),
                       "time.gust.amplitude_m_s: 40.0 is outside the allowed range [-30, 30]"),
    "gust gradient": (edit(r"gradient_m = 10.0", "gradient_m = 0.1"),
                      "time.gust.gradient_m: 0.1 is outside the allowed range [0.5, 500]"),
    "gust text": (edit(r"gradient_m = 10.0", 'gradient_m = "10"'), "time.gust.gradient_m: must be a number, got '10'"),
    "time not table": (EXPLICIT.split("[time]")[0] + "time = 1\n", "time: must be a table"),
    "onset without sweep": (EXPLICIT.replace("speeds_m_s = [22.0, 26.0]", "onset_factors = [1.0]"),
                            "time.cases[0]: nonlinear_integrated: onset_factors place the runs"),
    "default doublet after the end": (EXPLICIT.replace("duration_s = 2.0", "duration_s = 0.1"),
                                      "time.duration_s: 0.1 s ends before the default doublet starts"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_values(case):
    text, message = BAD[case]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "s.toml")
    msg = str(info.value)
    assert msg.startswith("s.toml: ") and message in msg and "\n" not in msg, msg


def test_preload_has_no_time_runs(tmp_path):
    (tmp_path / "wing.toml").write_text("")
    text = 'schema_version = 1\nname = "p"\nmodel = "wing.toml"\n[preload]\ntip_forces_N = [0]\n[time]\n'
    with pytest.raises(ScenarioError, match="time: a preload scenario has no time-domain runs"):
        parse_scenario(text, "p.toml", tmp_path)
