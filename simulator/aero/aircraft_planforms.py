"""Lifting surfaces of an aircraft model as lattice planforms.

Each lifting component becomes one :class:`~simulator.aero.planform.Planform`, twisting about its
elastic axis (so that a deformed lattice follows the beam it is splined to), with its control
surfaces placed by station coordinate. Box density is set per metre of span, so a refined model
keeps its aspect ratio of boxes. Every lattice of a model is held to
:data:`~simulator.aero.lattice.MAX_BOXES` boxes where its planforms are made
(:func:`check_lattice_size`: ModelError naming the model file or the scenario's ``[lattice]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simulator.aero.lattice import BYTES_PER_BOX_PAIR, MAX_BOXES, Lattice
from simulator.aero.planform import Planform, build_lattice
from simulator.model.aircraft import AircraftModel, Component, Role
from simulator.model.toml_io import ModelError


@dataclass(frozen=True)
class LatticeDensity:
    """Box counts of an aircraft lattice.

    boxes_per_metre : spanwise boxes per metre of span (at least one per station segment)
    n_chord         : chordwise boxes on every strip
    """

    boxes_per_metre: float = 20.0
    n_chord: int = 8

    def __post_init__(self):
        if not 0.5 <= self.boxes_per_metre <= 1000.0:
            raise ValueError(f"boxes_per_metre = {self.boxes_per_metre} outside [0.5, 1000]")
        if not 1 <= self.n_chord <= 64:
            raise ValueError(f"n_chord = {self.n_chord} outside [1, 64]")


SURFACE_IDS = {Role.CENTRE_BODY: 0, Role.RIGHT_WING: 1, Role.LEFT_WING: 2}

def _lifting(model: AircraftModel, roles: tuple[Role, ...] | None) -> list[Component]:
    return [c for c in model.components if c.lifting and (roles is None or c.role in roles)]


def _strips(component: Component, density: LatticeDensity) -> list[int]:
    """Spanwise boxes of each station segment of a lifting component at ``density``."""
    widths = np.abs(np.diff(component.stations))
    return [max(1, math.ceil(w * density.boxes_per_metre - 1e-9)) for w in widths]


def model_planforms(
    model: AircraftModel, density: LatticeDensity = LatticeDensity(), roles: tuple[Role, ...] | None = None
) -> tuple[Planform, ...]:
    """Planforms of the lifting components of ``model`` (all, or those of ``roles``); ModelError
    when their lattice would exceed :data:`MAX_BOXES` boxes (:func:`check_lattice_size`)."""
    check_lattice_size(model, density, roles)
    return tuple(
        Planform(
            leading_edge=c.leading_edge,
            chord=c.chord,
            twist=c.twist,
            twist_axis=c.ea_chord_fraction,
            span_coordinate=c.stations,
            n_span=_strips(c, density),
            n_chord=density.n_chord,
            control_surfaces=c.control_surfaces,
            surface_id=SURFACE_IDS[c.role],
            name=c.name,
        )
        for c in _lifting(model, roles)
    )


def model_lattice(model: AircraftModel, density: LatticeDensity = LatticeDensity()) -> Lattice:
    """The undeformed lattice of the whole model."""
    return build_lattice(model_planforms(model, density))


def lattice_size(model: AircraftModel, density: LatticeDensity = LatticeDensity(),
                 roles: tuple[Role, ...] | None = None) -> int:
    """Boxes of :func:`model_lattice` of ``model`` at ``density`` (of the components of ``roles``
    when given), counted without building it."""
    return sum(sum(_strips(c, density)) * density.n_chord for c in _lifting(model, roles))


def check_lattice_size(model: AircraftModel, density: LatticeDensity, roles: tuple[Role, ...] | None = None, *,
                       scenario: str | None = None, lattice: str = "a lattice", remedy: str = "") -> int:
    """The boxes of the lattice of ``model`` at ``density`` (:func:`lattice_size`), at most
    :data:`MAX_BOXES`; ModelError otherwise, naming the ``scenario`` file's ``[lattice]`` when the
    density is that file's, else the model file's lifting span, with ``lattice`` naming the
    lattice in the message and ``remedy`` (", or ...") added to its way out."""
    n = lattice_size(model, density, roles)
    if n <= MAX_BOXES:
        return n
    bpm, nc = density.boxes_per_metre, density.n_chord
    span = sum(float(c.stations[-1] - c.stations[0]) for c in _lifting(model, roles))
    why = (f"at most {MAX_BOXES} (the doublet lattice takes about {BYTES_PER_BOX_PAIR / 1e3:g} kB x boxes^2 "
           f"of memory, {BYTES_PER_BOX_PAIR * MAX_BOXES ** 2 / 1e9:.0f} GB at {MAX_BOXES})")
    if scenario:
        raise ModelError(f"{scenario}: lattice: boxes_per_metre = {bpm:g} x chordwise_boxes = {nc} on the {span:g} m "
                         f"lifting span of {model.source} make {n} boxes; {why}: boxes_per_metre x chordwise_boxes "
                         f"up to about {MAX_BOXES / span:.3g} here")
    raise ModelError(f"{model.source}: components: the {span:g} m lifting span makes {n} boxes of {lattice} "
                     f"({bpm:g} boxes per metre x {nc} chordwise); {why}: a lifting span up to about "
                     f"{MAX_BOXES / (bpm * nc):.3g} m{remedy}")
