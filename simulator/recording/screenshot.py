"""A screenshot of a recording replayed in the rerun viewer, headless.

The viewer runs as ``flexwing replay`` starts it (an MCAP recording logged through to an rrd,
servers on 127.0.0.1) with ``--headless --window-size WxH``; this module drives it through
rerun's viewer client (``rerun.Viewer``): it waits until the recording is loaded, pauses the
``time`` timeline at the chosen instant, lets the viewer's start-up notices fade and takes the
picture of the whole window.  The viewer is stopped when the picture is taken.  Headless
rendering needs a Vulkan driver (on a machine without a GPU: Debian's mesa-vulkan-drivers).

    python -m simulator.recording.screenshot RECORDING PNG [--at SECONDS] [--size 1280x720]
"""

from __future__ import annotations

import argparse
import glob
import os
import socket
import sys
import time
from pathlib import Path

import rerun as rr

from simulator.archive import atomic_write

from . import blueprint as bp
from .readers import read_recording
from .replay import viewer

LOAD_TIMEOUT_S = 120.0
NOTICE_FADE_S = 12.0          # the viewer's start-up notices (renderer, headless mode) fade by then
ICD_DIRS = ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")


def vulkan_driver() -> bool:
    """Whether a Vulkan driver (an ICD file, or one named by the loader's variables) is
    installed: the viewer renders only with one."""
    named = os.environ.get("VK_DRIVER_FILES") or os.environ.get("VK_ICD_FILENAMES")
    return bool(named) or any(glob.glob(os.path.join(d, "*.json")) for d in ICD_DIRS)


def free_port() -> int:
    """A free TCP port on loopback."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def connect(proc, port: int, timeout: float = LOAD_TIMEOUT_S) -> rr.Viewer:
    """The viewer client of the viewer started as ``proc`` with its gRPC server on ``port``."""
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    deadline = time.monotonic() + timeout
    while True:
        if proc.poll() is not None:
            raise RuntimeError(f"the viewer exited with status {proc.returncode}")
        try:
            client = rr.Viewer.connect(url)
            client.get_state()
            return client
        except Exception:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.3)


def wait_loaded(client: rr.Viewer, end_ns: int, timeout: float = LOAD_TIMEOUT_S) -> None:
    """Wait until the viewer has loaded the recording up to its last frame at ``end_ns``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = client.get_state()
        timelines = [t for r in state.recordings for t in r.timelines if t.name == bp.TIMELINE]
        if not state.loading and timelines and timelines[0].end == end_ns:
            return
        time.sleep(0.2)
    raise RuntimeError(f"the viewer did not load the recording in {timeout:g} s")


def screenshot(recording: str | Path, png: str | Path, at: float | None = None,
               size: tuple[int, int] = (1280, 720), fade_s: float = NOTICE_FADE_S) -> Path:
    """Write ``png`` (atomically): the viewer's window on ``recording`` (``.rrd`` or ``.mcap``)
    paused at time ``at`` [s] (None: the last frame), ``size`` in logical points."""
    rec = read_recording(recording)
    t = float(rec.time[-1]) if at is None else float(at)
    if not 0.0 <= t <= rec.time[-1]:
        raise ValueError(f"--at {t:g} s is outside the recording's [0, {rec.time[-1]:g}] s")
    end_ns = round(float(rec.time[-1]) * 1e9)
    port = free_port()
    with viewer(recording, port=port, extra_args=["--headless", "--window-size", f"{size[0]}x{size[1]}"]) as proc:
        client = connect(proc, port)
        wait_loaded(client, end_ns)
        client.set_time(bp.TIMELINE, duration=t, play_state="paused")
        time.sleep(fade_s)
        data = client.take_screenshot()
    return atomic_write(png, lambda f: f.write(data))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m simulator.recording.screenshot",
                                     description="screenshot of a recording replayed in the rerun viewer (headless)")
    parser.add_argument("recording", help="recording written by flexwing (.rrd or .mcap)")
    parser.add_argument("png", help="the PNG to write")
    parser.add_argument("--at", type=float, default=None, help="time [s] to show (default: the last frame)")
    parser.add_argument("--size", default="1280x720", help="window size in logical points (default 1280x720)")
    args = parser.parse_args(argv)
    w, h = (int(v) for v in args.size.split("x"))
    print(screenshot(args.recording, args.png, args.at, (w, h)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
