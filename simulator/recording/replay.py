"""Open a recording in the rerun viewer: ``replay(path, web=False)``.

An ``.rrd`` opens as it is. An MCAP recording is read back (:func:`read_recording`) and logged
through the rerun sink into a temporary ``.rrd`` first, so that it shows with the same entities
and layout as a recording made with both sinks. The viewer's servers listen on loopback only
(127.0.0.1): its gRPC server always, and with ``web=True`` the web viewer it serves instead of
opening a native window.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from simulator.failures import OutputError

from .readers import read_recording
from .recording import RecordingReadError
from .recorder import time_ns
from .rerun_sink import RerunSink

LOOPBACK = "127.0.0.1"
GRPC_PORT = 9876          # rerun's default ports
WEB_PORT = 9090
STOP_TIMEOUT_S = 10.0


def mcap_to_rrd(mcap_path: str | Path, rrd_path: str | Path) -> Path:
    """Write the frames and root locus of an MCAP recording to a rerun file; returns its path."""
    recording = read_recording(mcap_path)
    sink = RerunSink(rrd_path, recording.metadata, name=recording.metadata.get("scenario") or "flexwing",
                     plots=recording.plots)
    try:
        for i in range(recording.n_frames):
            frame = recording.frame(i)
            sink.write_frame(frame, time_ns(frame.time))
        if recording.root_locus is not None:
            sink.write_root_locus(recording.root_locus, 0)
    finally:
        sink.close()
    return Path(rrd_path)


def rerun_executable() -> str:
    """The ``rerun`` command installed with rerun-sdk (next to this Python first)."""
    beside = Path(sys.executable).with_name("rerun")
    found = str(beside) if beside.exists() else shutil.which("rerun")
    if found is None:
        raise OutputError("the rerun viewer (the 'rerun' command of rerun-sdk) is not installed")
    return found


def viewer_command(rrd: str | Path, web: bool = False, port: int = GRPC_PORT, web_port: int = WEB_PORT,
                   extra_args: Sequence[str] = ()) -> list[str]:
    """The ``rerun`` command line that opens ``rrd``, its servers bound to loopback."""
    cmd = [rerun_executable(), str(rrd), "--bind", LOOPBACK, "--port", str(int(port)), *extra_args]
    if web:
        cmd += ["--web-viewer", "--web-viewer-port", str(int(web_port))]
    return cmd


RRD_MAGIC = b"RRF"  # the first bytes of rerun's .rrd files (then the encoding version, "2" now)


def _check_rrd_stream(path: Path) -> None:
    """rerun's reader opens the file (its stream header, its footer when there is one): a file
    it cannot read is refused here, not left to the viewer (which would log the error and serve
    an empty recording). A killed recording without its footer opens (up to its last message)."""
    import warnings

    from rerun.chunk import RrdReader

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            RrdReader(path)
    except Exception as exc:  # rerun raises its own error types for unreadable files
        raise RecordingReadError(f"{path}: not a readable rerun recording ({' '.join(str(exc).split())})") from None


def _rrd_of(path: Path, tmp: Path) -> Path:
    if not path.is_file():
        raise OutputError(f"{path}: no such recording file")
    suffix = path.suffix.lower()
    if suffix == ".rrd":
        try:
            with open(path, "rb") as f:
                head = f.read(len(RRD_MAGIC))
        except OSError as exc:
            raise RecordingReadError(f"{path}: cannot be read ({exc.strerror or exc})") from None
        if head != RRD_MAGIC:
            raise RecordingReadError(f"{path}: not an RRD recording (it does not start with the "
                                     f"{RRD_MAGIC.decode()} header of rerun's files)")
        _check_rrd_stream(path)
        return path
    if suffix != ".mcap":
        raise OutputError(f"{path}: a recording is an .rrd or an .mcap file")
    return mcap_to_rrd(path, tmp / (path.stem + ".rrd"))


@contextmanager
def viewer(path: str | Path, web: bool = False, *, port: int = GRPC_PORT, web_port: int = WEB_PORT,
           extra_args: Sequence[str] = ()) -> Iterator[subprocess.Popen]:
    """Run the rerun viewer on the recording ``path`` (``.rrd`` or ``.mcap``) for the block;
    yields the launcher process; the viewer is stopped when the block is left.
    ``extra_args``: more ``rerun`` options (e.g. ``--headless``)."""
    with tempfile.TemporaryDirectory(prefix="flexwing-replay-") as tmp:
        rrd = _rrd_of(Path(path), Path(tmp))
        # its own process group: the ``rerun`` command is a launcher that runs the viewer as its
        # child, and both are stopped together
        proc = subprocess.Popen(viewer_command(rrd, web, port, web_port, extra_args), start_new_session=True)
        try:
            yield proc
        finally:
            _stop_group(proc)


def _stop_group(proc: subprocess.Popen) -> None:
    """SIGTERM to the process group of ``proc`` (SIGKILL if it outlives STOP_TIMEOUT_S)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        deadline = time.monotonic() + STOP_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                os.killpg(proc.pid, 0)           # is any process of the group left?
            except ProcessLookupError:
                proc.wait()
                return
            proc.poll()
            time.sleep(0.05)
    proc.wait()


def replay(path: str | Path, web: bool = False) -> int:
    """Open the recording ``path`` (``.rrd`` or ``.mcap``) in the rerun viewer -- the native
    window, or with ``web`` the web viewer served on http://127.0.0.1:9090 -- and wait until the
    viewer ends; returns its exit status."""
    with viewer(path, web) as proc:
        return proc.wait()
