"""The real rerun viewer renders a recording headless, and its pictures show the aircraft and the
plots.

The viewer runs as ``flexwing replay`` starts it (an MCAP recording logged through to an rrd,
servers on 127.0.0.1) with ``--headless --window-size 1280x720``, on the software Vulkan driver
(Debian's mesa-vulkan-drivers) where there is no GPU; the test drives it through rerun's viewer
client (``rerun.Viewer``): it waits until the recording is loaded, pauses at the first and at the
last frame and takes screenshots of the window and of each view.

The aircraft flies: the static chain's frames are moved 20 m ahead and 2 m up over the second
they span, so the 3D view keeps it in the picture only by following it.

What the pictures must show (the layout and colours are the recording's: :mod:`.blueprint`,
:mod:`.style`)

* the 3D view: the surface mesh's orange, a wide shape (span 4.8 m against a 0.56 m chord seen
  from ahead and above), centred left to right (the eye is in the plane of symmetry, looking at
  the aircraft's centre) and as much on either side; the right wing's beam axis (green) on the
  left of the picture and the left wing's (magenta) on the right, as seen from ahead;
* bending: from the first frame (undeformed) to the last (1 g) the outer tenths of the span rise
  in the picture relative to the middle tenth as a pinhole projection has it: the tip deflection
  times cos 35 deg (the eye's elevation) times the picture's scale at the aircraft (span in
  pixels / span in metres), within a factor 2 either way (the outer tenths lie inboard of the
  tip, and perspective shrinks the tips a little);
* each plot view: pixels of its series' colours (a drawn line); the root-locus view: pixels of
  the branch colours.
"""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest
from PIL import Image

from simulator.recording import McapSettings, Recorder
from simulator.recording.blueprint import EYE_DIRECTION
from simulator.recording.replay import viewer
from simulator.recording.screenshot import connect, free_port, vulkan_driver, wait_loaded
from simulator.recording.style import BEAM_RGBA, PLOT_RGBA, SURFACE_RGBA, rgba8

PLOTS = {"tip": ("tip_deflection_m", "tip_foreshortening_m"), "twist": ("tip_twist_rad",), "load": ("load_factor",)}


pytestmark = pytest.mark.skipif(
    not vulkan_driver(),
    reason="no Vulkan driver (ICD) installed: the rerun viewer cannot render here "
           "(Debian: apt-get install mesa-vulkan-drivers, as .ci/run does)")


def _mask(image: np.ndarray, rgba, tol: int = 40) -> np.ndarray:
    """Pixels within ``tol`` of the colour (8-bit RGB)."""
    return np.all(np.abs(image[..., :3].astype(int) - np.array(rgba8(rgba)[:3])) <= tol, axis=-1)


def _png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


@pytest.fixture(scope="module")
def shots(tmp_path_factory, frames, root_locus, rerun_env):
    """Screenshots: the window and every view at the last frame, the 3D view at the first."""
    out = tmp_path_factory.mktemp("viewer")
    mcap = out / "sweep.mcap"
    with Recorder(mcap, scenario="viewer test", plots=PLOTS, mcap_settings=McapSettings()) as rec:
        for f in frames:
            rec.write(dataclasses.replace(f, body_position=[-20.0 * f.time, 0.0, 2.0 * f.time]))
        rec.write_root_locus(root_locus)
    end_ns = round(frames[-1].time * 1e9)
    port = free_port()
    with pytest.MonkeyPatch.context() as mp:
        for key in ("XDG_CONFIG_HOME", "XDG_DATA_HOME", "XDG_RUNTIME_DIR"):
            mp.setenv(key, rerun_env[key])
        with viewer(mcap, port=port, extra_args=["--headless", "--window-size", "1280x720"]) as proc:
            client = connect(proc, port)
            wait_loaded(client, end_ns)
            views = {v.name: v for v in client.get_state().views}
            client.set_time("time", duration=0.0, play_state="paused")
            first = _png(client.take_screenshot(views["aircraft"].view_id))
            client.set_time("time", duration=frames[-1].time, play_state="paused")
            window = _png(client.take_screenshot())
            last = {name: _png(client.take_screenshot(v.view_id)) for name, v in views.items()}
    for name, image in (("window", window), ("aircraft_first", first), ("aircraft_last", last["aircraft"])):
        Image.fromarray(image).save(out / f"{name}.png")       # kept for a look when a check fails
    return {"window": window, "first": first, "last": last, "views": views}


def test_window_is_not_blank(shots):
    window = shots["window"]
    assert window.shape[0] >= 700 and window.shape[1] >= 1200
    assert window.std() > 20                                      # a picture, not a flat fill
    assert _mask(window, SURFACE_RGBA).sum() > 0.01 * window.shape[0] * window.shape[1]


def test_views_are_the_blueprints(shots):
    kinds = {name: v.view_class for name, v in shots["views"].items()}
    assert kinds == {"aircraft": "3D", "tip": "TimeSeries", "twist": "TimeSeries", "load": "TimeSeries",
                     "root locus (Re, -Im) [1/s]": "2D"}


def _aircraft(image):
    m = _mask(image, SURFACE_RGBA)
    rows, cols = np.nonzero(m)
    return m, rows, cols


def test_aircraft_in_the_3d_view(shots):
    image = shots["last"]["aircraft"]
    h, w = image.shape[:2]
    m, rows, cols = _aircraft(image)
    assert m.sum() > 0.015 * h * w
    width, height = cols.max() - cols.min(), rows.max() - rows.min()
    assert width > 0.6 * w and width > 3 * height                  # the span, seen from ahead
    assert abs(0.5 * (cols.min() + cols.max()) - 0.5 * w) < 0.03 * w
    left, right = m[:, : w // 2].sum(), m[:, w // 2:].sum()
    assert abs(left - right) < 0.1 * (left + right)
    starboard, port = _mask(image, BEAM_RGBA[1]), _mask(image, BEAM_RGBA[2])
    assert starboard.sum() > 50 and port.sum() > 50
    assert np.nonzero(starboard)[1].mean() < 0.5 * w < np.nonzero(port)[1].mean()


def _tip_rise(image) -> float:
    """Rows [px] by which the outer tenths of the span stand above the middle tenth."""
    m, rows, cols = _aircraft(image)
    lo, hi = cols.min(), cols.max()
    tenth = 0.1 * (hi - lo)
    centre = 0.5 * (lo + hi)
    tips = rows[(cols < lo + tenth) | (cols > hi - tenth)].mean()
    middle = rows[np.abs(cols - centre) < 0.5 * tenth].mean()
    return float(middle - tips)


def test_bending_shows(shots, frames):
    last = frames[-1]
    span_m = np.ptp(np.vstack(last.beam_nodes)[:, 1])
    _, _, cols = _aircraft(shots["last"]["aircraft"])
    scale = (cols.max() - cols.min()) / span_m                          # px / m at the aircraft
    elevation = np.arctan2(EYE_DIRECTION[2], np.hypot(*EYE_DIRECTION[:2]))
    expected = last.scalars["tip_deflection_m"] * np.cos(elevation) * scale
    rise = _tip_rise(shots["last"]["aircraft"]) - _tip_rise(shots["first"])
    assert 0.5 * expected < rise < 2.0 * expected, (rise, expected)


@pytest.mark.parametrize("view, names", list(PLOTS.items()))
def test_plots_show_their_series(shots, view, names):
    image = shots["last"][view]
    order = ("load_factor", "tip_deflection_m", "tip_twist_rad", "tip_foreshortening_m")   # the frames' scalars
    for name in names:
        colour = PLOT_RGBA[order.index(name) % len(PLOT_RGBA)]
        assert _mask(image, colour, tol=50).sum() > 100, name


def test_root_locus_shows(shots):
    image = shots["last"]["root locus (Re, -Im) [1/s]"]
    for colour in BEAM_RGBA:
        assert _mask(image, colour, tol=50).sum() > 100
