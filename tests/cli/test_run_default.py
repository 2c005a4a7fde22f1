"""The full default ``flexwing run`` (the built-in flying wing's body-freedom-flutter study:
60-speed four-case sweep, four 10 s time-domain runs) and ``flexwing run`` on the Goland
preload scenario; both slow (minutes), run with ``python -m pytest -m slow``.

References: the seed paper's linear body-freedom-flutter speed of the flying wing, 30.0 m/s
(shared/reference/benchmarks.md; the model is calibrated to it, the sweep's 0.65 m/s spacing and
the Roger fit leave 1 %); below and above the onset: the recorded pitch-rate oscillation after
the doublet decays at 0.95 x and grows at 1.05 x the onset (the sweep's verdict); where the
run is linear (the linear cases; the nonlinear case below the onset, at small amplitude) its
envelope's rate is that of the model's root of the crossing branch within 15 % of |Re| +
0.05 1/s (the other roots' share of the envelope over 9 s; measured 1-3 %).  Above the onset
the nonlinear case's oscillation grows (its amplitude in the last second recorded above that in
the second after the doublet), which the linearised root does not describe, and a run may end
early only there, when a wing leaves its ROM's training envelope.
"""

from __future__ import annotations

import numpy as np
import pytest

from simulator.recording import read_recording
from simulator.run import run

from .run_support import SCENARIOS, cache, env, out_folder, rerun  # noqa: F401 (fixtures)
from .test_run_study import _envelope

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def default_run(tmp_path_factory, cache):
    folder = out_folder(tmp_path_factory.mktemp("default"), cache)
    return folder, run(None, folder, quiet=True)


def test_default_job_is_the_bff_study(default_run, env):
    folder, summary = default_run
    assert summary["job"] == "bff_study"
    cases = summary["stability"]["cases"]
    assert cases["linear_integrated"]["critical_speed_m_s"] == pytest.approx(30.0, rel=0.01)
    assert cases["linear_integrated"]["branch"] == "short period"
    names = [r["name"] for r in summary["time_runs"]]
    assert names == ["linear_integrated_0.95x_onset", "linear_integrated_1.05x_onset",
                     "nonlinear_integrated_0.95x_onset", "nonlinear_integrated_1.05x_onset"]
    for entry in summary["time_runs"]:
        ended = entry["ended_early"]
        if ended is None:
            assert entry["frames"] == 201
        else:
            assert entry["case"] == "nonlinear_integrated" and entry["onset_factor"] > 1.0, entry["name"]
            assert "training envelope" in ended["reason"] and 3.0 < ended["t_s"] < 10.0, ended
            assert entry["frames"] < 201
        onset = cases[entry["case"]]["critical_speed_m_s"]
        assert entry["speed_m_s"] == pytest.approx(entry["onset_factor"] * onset)
        rec = read_recording(entry["rrd"])
        assert rec.complete and rec.n_frames == entry["frames"] and rec.root_locus is not None
        y, t = rec.scalars["pitch_rate_rad_s"], rec.time
        amplitude = [np.abs(y[(t >= a) & (t < a + 1.0)]).max() for a in (1.0, float(t[-1]) - 1.0)]
        assert (amplitude[1] > amplitude[0]) == (entry["onset_factor"] > 1.0), (entry["name"], amplitude)
        if entry["case"] == "linear_integrated" or entry["onset_factor"] < 1.0:
            rate, _ = _envelope(t, y, after=1.0)
            root = entry["roots"]["onset_branch"]
            assert abs(rate - root["real_per_s"]) < 0.15 * abs(root["real_per_s"]) + 0.05, (entry["name"], rate, root)
        check = rerun(env, "mcap", "check", entry["mcap"])
        assert check.returncode == 0, check.stdout + check.stderr
    verify = rerun(env, "rrd", "verify", *[e["rrd"] for e in summary["time_runs"]])
    assert verify.returncode == 0, verify.stdout + verify.stderr
    assert len(summary["plots"]) == 9 and all((folder / p).is_file() for p in summary["plots"])


def test_goland_preload_scenario(tmp_path):
    """The preload scenario through the main job: the cantilever's summary and the preload
    table (no time-domain runs)."""
    summary = run(str(SCENARIOS / "goland_preload.toml"), tmp_path / "out", quiet=True)
    assert summary["job"] == "goland_preload" and "one_g_held_at_centre" not in summary
    assert [row["tip_force_N"] for row in summary["preload"]] == [-100000.0, 0.0, 50000.0, 100000.0, 200000.0]
    assert "time_runs" not in summary and (tmp_path / "out" / "summary.json").is_file()
