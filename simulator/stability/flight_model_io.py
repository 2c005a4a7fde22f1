"""Versioned ``.npz`` storage of a :class:`~simulator.stability.linearise.FlightModel`.

What a time-domain model of the flight about a trim needs: the trim (speed, density, angle of
attack, elevon, thrust, the trimmed shape and CMS coordinates), the tangent model (mass,
stiffness and damping in the flight coordinates, their names and kinds, the nodal motions of
the coordinates, the map to the CMS coordinates), the GAF tables and the Roger fit.

The file holds a format version, the metadata as JSON and every array, with a SHA-256 content
hash over all of them: an archive of :mod:`simulator.archive`, written atomically (a partial
file renamed over the target).  :func:`load_flight_model` refuses, with
:class:`FlightModelFormatError` naming the file, anything that is not a whole flight-model file
of this format version (empty, truncated, edited, another format).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from simulator.aero.rfa import RogerRFA
from simulator.archive import array_digest, read_archive, write_archive
from simulator.flight.trim import TrimVariant

from .linearise import FlightModel
from .naming import Coordinate, CoordinateKind

__all__ = ["FORMAT_VERSION", "FlightModelFormatError", "save_flight_model", "load_flight_model"]

FORMAT_VERSION = 1
_MODEL_ARRAYS = ("mass", "stiffness", "damping", "structural_stiffness", "load_stiffness", "gaf",
                 "k_values", "trial", "test", "displacement", "rotation")
_OPTIONAL = ("eta", "elastic_map")
_RFA_ARRAYS = ("A0", "A1", "A2", "lags", "lag_roots", "rel_error_k", "rel_error_element")


class FlightModelFormatError(ValueError):
    """The file is not a readable flight model of this format version."""


def _arrays(model: FlightModel) -> dict[str, np.ndarray]:
    out = {name: np.asarray(getattr(model, name)) for name in _MODEL_ARRAYS}
    for name in _OPTIONAL:
        value = getattr(model, name)
        out[name] = np.zeros((0,)) if value is None else np.asarray(value)
    out.update({f"rfa_{name}": np.asarray(getattr(model.rfa, name)) for name in _RFA_ARRAYS})
    return out


def _meta(model: FlightModel) -> str:
    return json.dumps({
        "speed": model.speed, "density": model.density, "alpha": model.alpha, "elevon": model.elevon,
        "thrust": model.thrust, "variant": None if model.variant is None else model.variant.value,
        "coordinates": [[c.name, c.kind.value] for c in model.coordinates], "c_ref": model.c_ref,
    }, sort_keys=True)


def save_flight_model(model: FlightModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` (``.npz`` appended if missing) atomically; returns the path."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    arrays = _arrays(model)
    meta = _meta(model)
    return write_archive(path, FORMAT_VERSION, meta, array_digest(arrays, [meta]), arrays)


def load_flight_model(path: str | Path) -> FlightModel:
    """Read a file written by :func:`save_flight_model` (module docstring)."""
    path = Path(path)
    names = [*_MODEL_ARRAYS, *_OPTIONAL, *(f"rfa_{n}" for n in _RFA_ARRAYS)]
    _, entries = read_archive(path, "flight-model", (FORMAT_VERSION,), FlightModelFormatError, "linearise again",
                              names)
    arrays = {n: entries[n] for n in names}
    meta_json = str(entries["metadata"])
    if array_digest(arrays, [meta_json]) != str(entries["content_hash"]):
        raise FlightModelFormatError(f"{path}: content hash mismatch (file corrupted or edited)")
    meta = json.loads(meta_json)
    rfa_parts = {n: arrays[f"rfa_{n}"] for n in _RFA_ARRAYS}
    lags, betas = rfa_parts["lags"], rfa_parts["lag_roots"]
    nb = rfa_parts["A0"].shape[1]
    rfa = RogerRFA(rfa_parts["A0"], rfa_parts["A1"], rfa_parts["A2"], lags, betas, arrays["k_values"],
                   float(meta["c_ref"]), np.hstack(list(lags)), np.vstack([np.eye(nb)] * betas.size),
                   -np.kron(np.diag(betas), np.eye(nb)), rfa_parts["rel_error_k"], rfa_parts["rel_error_element"])
    optional = {n: (None if arrays[n].size == 0 else arrays[n]) for n in _OPTIONAL}
    return FlightModel(
        speed=float(meta["speed"]), density=float(meta["density"]), alpha=float(meta["alpha"]),
        elevon=float(meta["elevon"]), thrust=float(meta["thrust"]),
        variant=None if meta["variant"] is None else TrimVariant(meta["variant"]),
        coordinates=tuple(Coordinate(n, CoordinateKind(k)) for n, k in meta["coordinates"]),
        rfa=rfa, **{n: arrays[n] for n in _MODEL_ARRAYS}, **optional,
    )
