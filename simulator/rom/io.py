"""Versioned ``.npz`` storage of a :class:`~simulator.rom.model.NonlinearROM`.

The file holds every array of the ROM, the metadata, a format version, the hash of the structural
model the ROM was identified from (``model_hash``), the identification key of what it was
identified from (``identification_key``: all model data, settings and code version the
identification reads; empty when not given) and a content hash over all of these.  The metadata
says whether the ROM is conservative (format version 4; version-3 files, which predate the
strain-energy ROM, are read as non-conservative).
:func:`load_rom` refuses a file that is not a readable ROM (empty, truncated, not a zip
archive), a different format version, a corrupted file (content hash), and -- when
``expected_model_hash`` or ``expected_key`` is given -- a ROM identified from something else.

Files are archives of :mod:`simulator.archive`, written atomically: a save cut off by a full
disk or a kill leaves the previous file (or none), never a partial one under the target's name.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from enum import Enum
from pathlib import Path

import numpy as np

from simulator.archive import read_archive, write_archive
from simulator.model.aircraft import AircraftModel
from simulator.structure.mesh import BeamMesh

from .model import ROM_VERSION, NonlinearROM, RomMetadata

FORMAT_VERSION = 4
READABLE_VERSIONS = (3, 4)
"""Version 4 adds the ``conservative`` flag to the metadata; a version-3 file (regression ROMs
only) reads as non-conservative."""

_ARRAYS = (
    "basis", "projector", "mass", "E1", "E2", "E3",
    "quad_index", "cubic_index", "fixed_dofs", "node_coordinates", "expansion2", "expansion3",
)  # fmt: skip
_OPTIONAL = ("span_axis", "envelope")  # arrays that may be None


class RomFormatError(ValueError):
    """The file is not a readable ROM of this format version, or its content hash does not match."""


class RomModelMismatchError(ValueError):
    """The ROM was identified from a different model, settings or code than the one expected."""


def _update(h, arr: np.ndarray) -> None:
    a = np.ascontiguousarray(arr)
    h.update(str(a.dtype.str).encode())
    h.update(str(a.shape).encode())
    h.update(a.tobytes())


def model_hash(mesh: BeamMesh, fixed_dofs: np.ndarray, extra: dict | None = None) -> str:
    """SHA-256 (hex, 16 chars) of a structural model: mesh geometry, sections, masses, constraints.

    ``extra`` (JSON-serialisable) is folded in, e.g. settings that change the FE model.
    """
    h = hashlib.sha256()
    for name in (
        "nodes", "elements", "zref", "EA", "EI_flap", "EI_chord", "GJ", "mass_per_length",
        "cg_offset", "shear_centre_offset", "torsional_inertia", "inertia_split",
    ):  # fmt: skip
        _update(h, np.asarray(getattr(mesh, name), dtype=float if name != "elements" else np.int64))
    for name in ("node", "mass", "offset", "inertia"):
        arr = np.asarray(getattr(mesh.lumped, name))
        _update(h, arr.astype(np.int64 if name == "node" else float))
    _update(h, np.sort(np.asarray(fixed_dofs, dtype=np.int64)))
    if extra:
        h.update(json.dumps(extra, sort_keys=True).encode())
    return h.hexdigest()[:16]


def _fold(h, value, where: str) -> None:
    """Fold one model value into ``h``: arrays, numbers, enums and (recursively) the fields of
    frozen dataclasses; ``name`` fields are labels the computation never reads and are skipped."""
    h.update(where.encode())
    if isinstance(value, np.ndarray):
        _update(h, value.astype(float) if value.dtype != bool else value)
    elif dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            if f.name != "name":
                _fold(h, getattr(value, f.name), f"{where}.{f.name}")
    elif isinstance(value, (tuple, list)):
        h.update(str(len(value)).encode())
        for i, item in enumerate(value):
            _fold(h, item, f"{where}[{i}]")
    elif isinstance(value, Enum):
        h.update(str(value.value).encode())
    elif isinstance(value, (bool, int, float, str)):
        h.update(repr(value).encode())
    else:
        raise TypeError(f"identification_key: cannot hash {where} of type {type(value).__name__}")


def identification_key(model: AircraftModel, settings_json: str) -> str:
    """SHA-256 (hex, 16 chars) of everything the identification of a wing ROM of ``model`` reads.

    That is every component of the model (the stick model is built from all of them, and the
    vortex-lattice test load of the right wing, ``simulator.aero.air_loads.wing_test_load``,
    sees the whole aircraft: planform, twist and washout, zero-lift angle, control surfaces,
    sections and point masses), the identification settings (``settings_json``, e.g.
    ``IdentificationSettings.to_json()``), the ROM code version and the file format version.
    Labels (model, component, flap and point-mass names, description, source) and the
    ``[reference]`` values, which the identification does not read, are left out.
    """
    h = hashlib.sha256()
    h.update(f"{ROM_VERSION}/format{FORMAT_VERSION}".encode())
    _fold(h, model.components, "components")
    h.update(json.dumps(json.loads(settings_json), sort_keys=True).encode())
    return h.hexdigest()[:16]


def _content_hash(arrays: dict[str, np.ndarray], meta_json: str, key: str) -> str:
    h = hashlib.sha256()
    for name in (*_ARRAYS, *_OPTIONAL):
        _update(h, arrays[name])
    h.update(meta_json.encode())
    h.update(key.encode())
    return h.hexdigest()


def _meta_json(meta: RomMetadata) -> str:
    return json.dumps(
        {
            "model_hash": meta.model_hash,
            "settings": meta.settings,
            "fit_residual": meta.fit_residual,
            "condition_number": meta.condition_number,
            "version": meta.version,
            "labels": list(meta.labels),
            "conservative": bool(meta.conservative),
        },
        sort_keys=True,
    )


def save_rom(rom: NonlinearROM, path: str | Path, key: str = "") -> Path:
    """Write the ROM to ``path`` (``.npz`` appended if missing) atomically; returns the path.

    key : the :func:`identification_key` of what the ROM was identified from ("" if unknown)
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    arrays = {name: np.asarray(getattr(rom, name)) for name in _ARRAYS}
    for name in _OPTIONAL:  # None is stored as an empty array
        value = getattr(rom, name)
        arrays[name] = np.zeros((0, 3)) if value is None else np.asarray(value)
    meta = _meta_json(rom.metadata)
    return write_archive(path, FORMAT_VERSION, meta, _content_hash(arrays, meta, key), arrays,
                         model_hash=rom.metadata.model_hash, identification_key=key)


def _read_entries(path: Path) -> dict:
    """The raw entries of a ROM file; RomFormatError for anything that is not a ROM file."""
    _, entries = read_archive(path, "ROM", READABLE_VERSIONS, RomFormatError, "re-identify the ROM",
                              (*_ARRAYS, *_OPTIONAL, "model_hash", "identification_key"))
    return entries


def load_rom(
    path: str | Path, expected_model_hash: str | None = None, expected_key: str | None = None
) -> NonlinearROM:
    """Read a ROM written by :func:`save_rom`, checking that it is a whole ROM file of this format
    version (RomFormatError) and, when given, its structural model hash and identification key
    (RomModelMismatchError)."""
    path = Path(path)
    entries = _read_entries(path)
    arrays = {name: entries[name] for name in (*_ARRAYS, *_OPTIONAL)}
    meta_json = str(entries["metadata"])
    stored_model = str(entries["model_hash"])
    stored_key = str(entries["identification_key"])
    if _content_hash(arrays, meta_json, stored_key) != str(entries["content_hash"]):
        raise RomFormatError(f"{path}: content hash mismatch (file corrupted or edited)")
    meta = json.loads(meta_json)
    if meta["model_hash"] != stored_model:
        raise RomFormatError(f"{path}: model hash in metadata and header differ")
    if expected_model_hash is not None and stored_model != expected_model_hash:
        raise RomModelMismatchError(
            f"{path}: ROM was identified from structural model {stored_model!r}, "
            f"expected {expected_model_hash!r}; re-identify it for this model"
        )
    if expected_key is not None and stored_key != expected_key:
        raise RomModelMismatchError(
            f"{path}: ROM was identified from other model data, settings or code "
            f"(key {stored_key or 'none'!r}, expected {expected_key!r})"
        )
    metadata = RomMetadata(
        model_hash=meta["model_hash"],
        settings=meta["settings"],
        fit_residual=float(meta["fit_residual"]),
        condition_number=float(meta["condition_number"]),
        version=meta["version"],
        labels=tuple(meta["labels"]),
        conservative=bool(meta.get("conservative", False)),  # absent in version 3
    )
    for name in _OPTIONAL:
        if arrays[name].size == 0:
            arrays[name] = None
    return NonlinearROM(**arrays, metadata=metadata)
