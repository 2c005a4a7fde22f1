"""``flexwing run SCENARIO``: every shipped scenario runs (shortened: few speeds, short
durations) and writes its summary, plots and recordings; the recordings pass rerun's own checks
(``rerun rrd verify``, ``rerun mcap check``), read back to what was logged, and show what the
stability sweep predicts.

References:

* round trip: the recorded scalars against the same run integrated independently
  (:func:`simulator.timesim.simulation.simulate` of the linear model, inputs as samples held
  zero order), to 1e-9 of each series' peak (the two integrate the same intervals: rounding);
  the MCAP's float64 and the rrd's float64 scalars equal; the rrd positions the MCAP's to
  float32;
* the viewer: a headless screenshot of a run's rrd shows the aircraft's orange surface in the
  3D view (the left three fifths of the window, blueprint.VIEW_SHARES) and the plots' series
  colours on the right (the layout and colours of simulator/recording/blueprint.py, style.py);
* below and above the flutter onset: the linear elastic case at 0.95 and 1.05 x the onset of its
  sweep (the first wing torsion, 26 Hz): the envelope of the tip twist after the doublet decays
  below the onset and grows above it (the sweep's verdict), at the real part of the model's
  root of that branch within 15 % of |Re| + 0.5 1/s and its frequency within 5 % (the other
  decaying roots' share of the envelope over the fitted window, 7-8 frames per cycle; from the
  measured fits: 1-8 % off).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from simulator.recording import read_recording
from simulator.recording.screenshot import screenshot, vulkan_driver
from simulator.recording.style import PLOT_RGBA, SURFACE_RGBA, rgba8
from simulator.run import report, run
from simulator.scenario import load_scenario
from simulator.stability.cases import Case

from .run_support import SCENARIOS, cache, env, out_folder, rerun, resimulate, short_scenario  # noqa: F401

SUMMARY_KEYS = {"model", "mass", "modes", "rom", "one_g_held_at_centre", "job", "elapsed_s"}

SHORT = {
    "bff_study.toml": {r"^count = 60": "count = 5", r"^min_m_s = 18.0": "min_m_s = 26.0",
                       r"^max_m_s = 57.0.*$": "max_m_s = 34.0", r"^duration_s = 10.0": "duration_s = 0.5",
                       r"^pk = true.*$": "pk = false"},
    "elastic_flutter.toml": {r"^count = 31": "count = 16", r"^duration_s = 2.0": "duration_s = 0.5"},
    "gust_encounter.toml": {r"^duration_s = 6.0": "duration_s = 1.0"},
    "elevon_doublet.toml": {r"^duration_s = 6.0": "duration_s = 1.0"},
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, cache):
    """Each shortened scenario run once: name -> (scenario file, output folder, summary)."""
    out = {}
    for name, edits in SHORT.items():
        tmp = tmp_path_factory.mktemp(name.removesuffix(".toml"))
        path = short_scenario(tmp, name, edits)
        folder = out_folder(tmp, cache)
        out[name] = (path, folder, run(str(path), folder, quiet=True))
    return out


@pytest.mark.parametrize("name", SHORT)
def test_scenario_writes_its_outputs(runs, env, name):
    path, folder, summary = runs[name]
    scenario = load_scenario(path)
    assert SUMMARY_KEYS <= set(summary) and summary["job"] == scenario.name
    assert summary["rom"]["source"] == str(folder / "right_wing_rom.npz")          # the cache reused
    assert json.loads((folder / "summary.json").read_text()) == summary
    assert ("stability" in summary) == scenario.sweep
    if scenario.sweep:
        assert all((folder / f"root_locus_{c.value}.png").is_file() for c in scenario.settings.cases)
    time = scenario.time
    expected = len(time.cases) * len(time.speeds or time.onset_factors)
    assert len(summary["time_runs"]) == expected
    frames = time.times().size
    for entry in summary["time_runs"]:
        assert entry["frames"] == frames
        mcap, rrd = read_recording(entry["mcap"]), read_recording(entry["rrd"])
        for rec in (mcap, rrd):
            assert rec.complete and rec.n_frames == frames
            np.testing.assert_allclose(rec.time, time.times(), atol=0.5e-9)
            assert {"tip_deflection_m", "pitch_angle_rad", "load_factor", "q_1", "elevon_rad",
                    "gust_m_s"} <= set(rec.scalars)
            assert (rec.root_locus is not None) == scenario.sweep
        for key in mcap.scalars:
            np.testing.assert_array_equal(mcap.scalars[key], rrd.scalars[key])
        np.testing.assert_array_equal(rrd.surface_vertices, mcap.surface_vertices.astype(np.float32))
        check = rerun(env, "mcap", "check", entry["mcap"])
        assert check.returncode == 0, check.stdout + check.stderr
    verify = rerun(env, "rrd", "verify", *[e["rrd"] for e in summary["time_runs"]])
    assert verify.returncode == 0, verify.stdout + verify.stderr
    assert not list(folder.glob("*.part*"))
    assert any(line.startswith("time run") for line in report(summary))


@pytest.mark.parametrize("name, run_index", [("gust_encounter.toml", 0), ("elastic_flutter.toml", 1)])
def test_recording_is_the_integrated_run(runs, flying_wing_rom, name, run_index):
    """What was logged reads back equal to the run integrated independently (module docstring)."""
    path, _, summary = runs[name]
    scenario = load_scenario(path)
    entry = summary["time_runs"][run_index]
    y, columns = resimulate(flying_wing_rom, scenario.time, Case(entry["case"]), entry["speed_m_s"],
                            scenario.settings)
    rec = read_recording(entry["mcap"])
    for key, j in columns.items():
        scale = max(np.abs(y[:, j] - y[0, j]).max(), 1e-300)
        np.testing.assert_allclose(rec.scalars[key], y[:, j], rtol=0, atol=1e-9 * scale, err_msg=key)
    u = scenario.time.inputs(scenario.time.times(), entry["speed_m_s"])
    np.testing.assert_array_equal(rec.scalars["elevon_rad"], u[:, 0])
    np.testing.assert_array_equal(rec.scalars["gust_m_s"], u[:, 2])


def _envelope(t: np.ndarray, y: np.ndarray, after: float) -> tuple[float, float]:
    """(slope [1/s] of log |peaks|, frequency [Hz] from the mean spacing of the peaks, two
    per period) of y after time ``after``."""
    s = (t > after)
    t, y = t[s], y[s] - np.mean(y[s])
    peaks = [i for i in range(1, len(y) - 1) if abs(y[i]) >= abs(y[i - 1]) and abs(y[i]) >= abs(y[i + 1])
             and abs(y[i]) > 0]
    rate = float(np.polyfit(t[peaks], np.log(np.abs(y[peaks])), 1)[0])
    return rate, float(0.5 / np.mean(np.diff(t[peaks])))


def test_runs_below_and_above_the_onset(runs):
    """The linear elastic case at 0.95 and 1.05 x its onset (module docstring)."""
    _, _, summary = runs["elastic_flutter.toml"]
    onset = summary["stability"]["cases"]["linear_elastic"]
    assert onset["branch"] == "first wing torsion"
    for entry in summary["time_runs"]:
        rec = read_recording(entry["mcap"])
        rate, frequency = _envelope(rec.time, rec.scalars["tip_twist_rad"], after=0.2)
        root = entry["roots"]["onset_branch"]
        assert np.sign(rate) == np.sign(entry["onset_factor"] - 1.0), (entry["name"], rate)
        assert abs(frequency - root["frequency_hz"]) < 0.05 * root["frequency_hz"], (entry["name"], frequency, root)
        assert abs(rate - root["real_per_s"]) < 0.15 * abs(root["real_per_s"]) + 0.5, (entry["name"], rate, root)


def _colour(image: np.ndarray, rgba, tol: int = 40) -> np.ndarray:
    return np.all(np.abs(image[..., :3].astype(int) - np.array(rgba8(rgba)[:3])) <= tol, axis=-1)


@pytest.mark.skipif(not vulkan_driver(), reason="no Vulkan driver (ICD) installed: the rerun viewer cannot "
                    "render here (Debian: apt-get install mesa-vulkan-drivers, as .ci/run does)")
def test_screenshot_of_a_run_shows_the_aircraft_and_the_plots(runs, tmp_path):
    """The viewer's window on the bff study's run above the onset, at its last frame."""
    _, _, summary = runs["bff_study.toml"]
    rrd = summary["time_runs"][1]["rrd"]                                    # linear, 1.05 x onset
    image = np.asarray(Image.open(screenshot(rrd, tmp_path / "shot.png", fade_s=0.0)).convert("RGB"))
    h, w = image.shape[:2]
    assert image.std() > 20
    split = int(0.6 * w)
    aircraft = _colour(image, SURFACE_RGBA)
    assert aircraft[:, :split].sum() > 0.01 * h * w and aircraft[:, split:].sum() < 0.1 * aircraft.sum()
    assert _colour(image[:, split:], PLOT_RGBA[0], tol=50).sum() > 100                 # a drawn series


@pytest.mark.parametrize("text, fragment", [
    ('schema_version = 1\nname = "x"\n[time]\nspeeds_m_s = [25.0]\nduration_s = -1.0\n',
     "time.duration_s: -1.0 is outside the allowed range (0, 600]"),
    ('schema_version = 1\nname = "x"\n[time]\ncases = ["linear_integrated"]\nonset_factors = [1.05]\n',
     "time.cases[0]: linear_integrated: onset_factors place the runs relative to the flutter onset"),
    ('schema_version = 1\nname = "x"\nmodel = "../simulator/model/data/goland_wing.toml"\n'
     '[time]\nspeeds_m_s = [100.0]\n',
     "time: the time-domain runs need a free aircraft"),
])
def test_bad_scenario_refused_before_any_computation(tmp_path, capsys, text, fragment):
    """``flexwing run`` on a bad scenario: exit status 2, one line naming the file and the
    field, no output folder."""
    from simulator.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(text.replace("../simulator", str(SCENARIOS.parent / "simulator")))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"flexwing: error: {path}: ") and fragment in err[0], err
    assert not (tmp_path / "out").exists()
