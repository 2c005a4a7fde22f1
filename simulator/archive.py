"""Versioned ``.npz`` archives: the one file format of the wing ROM (:mod:`simulator.rom.io`),
the flight model (:mod:`simulator.stability.flight_model_io`) and the time-domain tables
(:mod:`simulator.timesim.tables_io`).

An archive holds a ``format_version``, a JSON ``metadata`` string, a SHA-256 ``content_hash``
and named arrays (and, for some formats, further string header entries).  It is written
atomically (:func:`atomic_write`: into a hidden ``.<name>.<pid>.partial`` file in the same
folder, flushed to disk and renamed over the target, so that a save cut off by a full disk or a
kill leaves the previous file, or none, never a partial one under the target's name; the next
write removes a killed writer's partial file).  :func:`read_archive` refuses, with the format's
own error class naming the file, anything that is not a whole archive of a version it reads
(empty, truncated, garbage, another format or version).  numpy only: the FMU reads archives at
run time.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["atomic_write", "array_digest", "write_archive", "read_archive"]


def _partial_path(path: Path, pid: int) -> Path:
    return path.with_name(f".{path.name}.{pid}.partial")


def _remove_stale_partials(path: Path) -> None:
    """Delete partial files of ``path`` left by writers that no longer run (killed mid-save)."""
    for partial in path.parent.glob(f".{path.name}.*.partial"):
        try:
            pid = int(partial.name[len(path.name) + 2 : -len(".partial")])
            if pid != os.getpid():
                os.kill(pid, 0)
            continue  # its writer still runs
        except ProcessLookupError:
            partial.unlink(missing_ok=True)
        except (ValueError, PermissionError, OSError):
            continue


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Write ``path`` through ``write(binary file)`` atomically: into a partial file beside it,
    flushed to disk, then renamed over ``path``. On any failure or interruption the partial file
    is removed and ``path`` is left as it was.  A symbolic link is followed (its target is
    replaced, the link kept); an existing file that is not a regular one (``/dev/stdout``, a
    named pipe, a device) is written in place, since a stream cannot be replaced."""
    path = Path(path)
    if path.exists() and not path.is_file() and not path.is_dir():  # before the link is resolved:
        with open(path, "wb") as f:  # /dev/stdout on a pipe links to no path ("pipe:[...]")
            write(f)
        return path
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    _remove_stale_partials(path)
    partial = _partial_path(path, os.getpid())
    try:
        with open(partial, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(partial, path)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    return path


def array_digest(arrays: dict[str, np.ndarray], texts: Iterable[str] = ()) -> str:
    """SHA-256 (hex) of named arrays -- in the order of their names: each name, dtype, shape and
    bytes -- followed by ``texts``."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(a.dtype.str.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    for text in texts:
        h.update(text.encode())
    return h.hexdigest()


def write_archive(path: str | Path, version: int, metadata: str, content_hash: str,
                  arrays: dict[str, np.ndarray], **header: str) -> Path:
    """Write an archive (module docstring) to ``path`` atomically; returns the path.  ``header``:
    further string entries beside ``metadata`` (names must not clash with the arrays')."""
    entries = dict(format_version=np.array(version), metadata=np.array(metadata),
                   content_hash=np.array(content_hash), **{k: np.array(v) for k, v in header.items()},
                   **arrays)
    return atomic_write(path, lambda f: np.savez(f, **entries))


def read_archive(path: str | Path, what: str, versions: tuple[int, ...], error: type[Exception],
                 again: str, required: Iterable[str] = ()) -> tuple[int, dict[str, np.ndarray]]:
    """(format version, every entry) of the archive at ``path``.  ``what`` names the format in
    messages ("ROM", "flight-model", ...), ``versions`` are those this code reads, ``again`` says
    what to do with a file of another version ("re-identify the ROM"), ``required`` are the
    entries beyond the header that must be there.  Raises ``error`` naming the file for anything
    else."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            if not hasattr(data, "files") or "format_version" not in data.files:
                raise error(f"{path}: not a flexwing {what} file (no format_version)")
            version = int(data["format_version"])
            if version not in versions:
                raise error(f"{path}: {what} format version {version}, this code reads version"
                            f"{'s' if len(versions) > 1 else ''} {', '.join(map(str, versions))}; {again}")
            missing = [n for n in ("metadata", "content_hash", *required) if n not in data.files]
            if missing:
                raise error(f"{path}: missing entries {missing}")
            return version, {name: np.array(data[name]) for name in data.files}
    except error:
        raise
    except Exception as exc:  # empty, truncated or garbage: whatever numpy and zipfile raise
        reason = " ".join(str(exc).split()) or "unreadable"
        raise error(f"{path}: not a readable {what} file ({type(exc).__name__}: {reason})") from None
