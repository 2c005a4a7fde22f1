"""Lifting surfaces of an aircraft model as lattice planforms.

Each lifting component becomes one :class:`~simulator.aero.planform.Planform`, twisting about its
elastic axis (so that a deformed lattice follows the beam it is splined to), with its control
surfaces placed by station coordinate. Box density is set per metre of span, so a refined model
keeps its aspect ratio of boxes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simulator.aero.lattice import Lattice
from simulator.aero.planform import Planform, build_lattice
from simulator.model.aircraft import AircraftModel, Role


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

# Most boxes of a lattice the doublet lattice takes. Its memory grows with the square of the box
# count n: a complex n x n normalwash and pressure matrix (16 n^2 bytes each) per reduced
# frequency -- the stability study keeps its 15 -- and the frequency-independent kernel set-up (5
# kernel points of every box pair, twice for a half lattice with its mirror image); measured 0.65
# to 1.2 kB x n^2 in all (1.2 kB: a cantilever's half lattice with its image), so 3000 boxes take
# up to 11 GB, half the memory of the machines the project runs on (23 GB), and minutes per lattice.
MAX_BOXES = 3000
BYTES_PER_BOX_PAIR = 1200


def model_planforms(
    model: AircraftModel, density: LatticeDensity = LatticeDensity(), roles: tuple[Role, ...] | None = None
) -> tuple[Planform, ...]:
    """Planforms of the lifting components of ``model`` (all, or those of ``roles``)."""
    out = []
    for c in model.components:
        if not c.lifting or (roles is not None and c.role not in roles):
            continue
        widths = np.abs(np.diff(c.stations))
        n_span = [max(1, math.ceil(w * density.boxes_per_metre - 1e-9)) for w in widths]
        out.append(
            Planform(
                leading_edge=c.leading_edge,
                chord=c.chord,
                twist=c.twist,
                twist_axis=c.ea_chord_fraction,
                span_coordinate=c.stations,
                n_span=n_span,
                n_chord=density.n_chord,
                control_surfaces=c.control_surfaces,
                surface_id=SURFACE_IDS[c.role],
                name=c.name,
            )
        )
    return tuple(out)


def model_lattice(model: AircraftModel, density: LatticeDensity = LatticeDensity()) -> Lattice:
    """The undeformed lattice of the whole model."""
    return build_lattice(model_planforms(model, density))


def lattice_size(model: AircraftModel, density: LatticeDensity = LatticeDensity()) -> int:
    """Boxes of :func:`model_lattice` of ``model`` at ``density``, counted without building it."""
    return sum(int(np.sum(p.n_span)) * p.n_chord for p in model_planforms(model, density))
