"""The output folders and files of the ``flexwing`` commands, checked before any computation.

A command checks every place it will write before it computes (OutputError naming the option
otherwise) and leaves nothing behind when it fails: the folders it created are removed again
while they are empty, and files are written atomically (:func:`simulator.archive.atomic_write`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from simulator.archive import atomic_write
from simulator.failures import OutputError, StdoutError

__all__ = ["prepare_output", "check_output_file", "write_output_file", "remove_empty"]


def _missing_folders(folder: Path) -> tuple[list[Path], Path]:
    """(the folders of ``folder``'s path that do not exist, deepest first; the deepest that does)."""
    missing = []
    p = folder
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    return missing, p


def prepare_output(out: Path, option: str = "--out") -> list[Path]:
    """Create the output folder (and its missing parents) and check that it takes files, before
    any computation; OutputError naming the ``option`` otherwise. Returns the folders created,
    deepest first."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: the output folder ({option}) is an existing file, not a folder")
    created, _ = _missing_folders(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        remove_empty(created)
        raise OutputError(f"{out}: the output folder ({option}) cannot be written: {exc.strerror or exc}") from None
    return created


def check_output_file(path: Path, option: str) -> Path:
    """A file the command will write (:func:`write_output_file`), checked before any computation:
    not a folder, its folder existing and taking a new file (tried) or to be created in an
    existing folder that takes one, or an existing stream (``/dev/stdout``, a pipe) open for
    writing; OutputError naming ``option`` otherwise. Creates nothing."""
    if path.is_dir():
        raise OutputError(f"{option}: {path} is a folder, not a file")
    if path.exists() and not path.is_file():  # a stream, its link not resolved (/dev/stdout on a pipe)
        if not os.access(path, os.W_OK):
            raise OutputError(f"{option}: {path} cannot be written")
        return path
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    missing, existing = _missing_folders(target.parent)
    if not existing.is_dir():
        raise OutputError(f"{option}: the folder {target.parent} cannot be created: {existing} is a file")
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        reason = exc.strerror or exc
        if missing:
            raise OutputError(f"{option}: the folder {target.parent} cannot be created in {existing}: {reason}") from None
        raise OutputError(f"{option}: the folder {target.parent} cannot be written: {reason}") from None
    return path


def write_output_file(path: Path, data: bytes) -> Path:
    """Write ``data`` to a file checked by :func:`check_output_file`, atomically, creating its
    missing folders (removed again when the write fails).  A stream whose reader has gone
    (``/dev/stdout`` into ``| head -1``, a named pipe) raises a broken
    :class:`~simulator.failures.StdoutError`, the command's exit status 141."""
    target = Path(os.path.realpath(path)) if path.is_symlink() and not path.exists() else path
    created, _ = _missing_folders(target.parent)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write(path, lambda f: f.write(data))
    except BrokenPipeError as exc:
        remove_empty(created)
        raise StdoutError(exc) from None
    except BaseException:
        remove_empty(created)
        raise


def remove_empty(folders: list[Path]) -> None:
    """Remove the folders (deepest first) while they are empty."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return
