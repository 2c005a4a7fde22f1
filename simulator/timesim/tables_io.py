"""``.npz`` storage of the time-domain model's tables (one :class:`TimeModelData` per speed),
with the settings they were built with, a format version and a SHA-256 content hash; written
atomically, refused with :class:`TablesFormatError` naming the file when not a whole table file
of this version.  numpy only: the FMU reads it at run time."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .model import TimeModelData

__all__ = ["FORMAT_VERSION", "TablesFormatError", "save_tables", "load_tables"]

FORMAT_VERSION = 1
_META = ("speed", "density", "alpha", "elevon", "thrust", "coordinates", "n_elastic", "c_ref")


class TablesFormatError(ValueError):
    """The file is not a readable time-model table of this format version."""


def _digest(arrays: dict[str, np.ndarray], meta: str) -> str:
    h = hashlib.sha256(meta.encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save_tables(tables, info: dict, path: str | Path) -> Path:
    """Write ``tables`` (TimeModelData at ascending speeds) and ``info`` (JSON-able build
    settings) to ``path`` atomically."""
    path = Path(path)
    arrays, meta = {}, {"info": info, "speeds": []}
    for i, d in enumerate(tables):
        for f in dataclasses.fields(d):
            if f.name not in _META and getattr(d, f.name) is not None:
                arrays[f"{i}/{f.name}"] = np.asarray(getattr(d, f.name), dtype=float)
        meta["speeds"].append({n: (list(v) if isinstance(v := getattr(d, n), tuple) else v) for n in _META})
    text = json.dumps(meta, sort_keys=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".part")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, format_version=np.array(FORMAT_VERSION), metadata=np.array(text),
                     content_hash=np.array(_digest(arrays, text)), **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_tables(path: str | Path) -> tuple[tuple[TimeModelData, ...], dict]:
    """(tables, info) of a file written by :func:`save_tables`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            entries = {n: np.array(z[n]) for n in z.files}
    except Exception as exc:
        raise TablesFormatError(f"{path}: not a readable time-model table ({type(exc).__name__}: {exc})") from None
    if "format_version" not in entries or int(entries["format_version"]) != FORMAT_VERSION:
        raise TablesFormatError(f"{path}: not a time-model table of format version {FORMAT_VERSION}")
    text = str(entries["metadata"])
    arrays = {n: a for n, a in entries.items() if "/" in n}
    if _digest(arrays, text) != str(entries["content_hash"]):
        raise TablesFormatError(f"{path}: content hash mismatch (file corrupted or edited)")
    meta = json.loads(text)
    names = [f.name for f in dataclasses.fields(TimeModelData) if f.name not in _META]
    tables = []
    for i, m in enumerate(meta["speeds"]):
        kw = {n: arrays[f"{i}/{n}"] for n in names if f"{i}/{n}" in arrays}
        tables.append(TimeModelData(coordinates=tuple(m["coordinates"]), n_elastic=int(m["n_elastic"]),
                                    **{n: float(m[n]) for n in _META if n not in ("coordinates", "n_elastic")},
                                    **kw))
    return tuple(tables), meta["info"]
