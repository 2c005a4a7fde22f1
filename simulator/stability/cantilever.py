"""Flutter model of a cantilever wing: clamped beam modes, generalised aerodynamic forces.

A cantilever model file (a right wing alone, :mod:`simulator.model`) gives the wing's beam FE
model (:mod:`simulator.structure`); its lowest clamped normal modes, mass-normalised, are the
generalised coordinates: ``M = I``, ``K = diag(omega^2)``.  Their aerodynamic forces Q(k) come
either from the doublet lattice on the model's lifting surface
(:mod:`simulator.aero`: lattice, beam spline, GAF; the root is a symmetry plane, the wall the
wing is clamped to) or from Theodorsen strips (:mod:`simulator.stability.strip_theory`).  Both
then go through the same Roger fit and state matrix, or the same p-k solver.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from simulator.aero.aircraft_planforms import LatticeDensity, model_planforms
from simulator.aero.gaf import modal_gaf
from simulator.aero.options import Symmetry
from simulator.aero.planform import build_lattice
from simulator.aero.spline import beam_spline, box_motion
from simulator.model.aircraft import AircraftModel, Role
from simulator.structure.modal import ModalResult
from simulator.structure.stick_model import build_stick_model, component_mesh
from simulator.structure.vibration import clamped_wing_modes

from .naming import Coordinate
from .state_space import StructuralModel
from .strip_theory import strip_gaf

__all__ = ["CantileverWing", "cantilever_wing"]

_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth")


@dataclass(frozen=True)
class CantileverWing:
    """The clamped right wing of a cantilever model and its lowest modes.

    model : AircraftModel (``model.is_cantilever``)
    nodes : (n, 3) m   beam nodes, root first
    modes : ModalResult of the clamped wing (shapes (6 n, m), mass-normalised)
    """

    model: AircraftModel
    nodes: np.ndarray
    modes: ModalResult

    @property
    def c_ref(self) -> float:
        return self.model.reference.chord

    def structure(self) -> StructuralModel:
        """``M = I``, ``K = diag(omega^2)`` [1/s^2] of the mass-normalised modes."""
        return StructuralModel.build(np.eye(self.modes.n_modes), np.diag(self.modes.eigenvalues))

    def coordinates(self) -> tuple[Coordinate, ...]:
        """Names of the modes from their kinetic energy per unit length in flap deflection
        (``m u_z^2``), twist (``I_ea theta_y^2``, I_ea about the elastic axis) and in-plane
        deflection (``m u_x^2``), summed over the nodes: "first bending", "first torsion", ..."""
        phi = self.modes.shapes.reshape(self.nodes.shape[0], 6, -1)
        comp = self.model.component(Role.RIGHT_WING)
        y = np.abs(self.nodes[:, 1])
        mass = np.interp(y, comp.stations, comp.mass_per_length)
        offset = np.interp(y, comp.stations, (comp.cg_chord_fraction - comp.ea_chord_fraction)
                           * comp.chord)
        i_ea = np.interp(y, comp.stations, comp.torsional_inertia) + mass * offset ** 2
        energy = np.stack([mass @ phi[:, 2] ** 2, i_ea @ phi[:, 4] ** 2, mass @ phi[:, 0] ** 2])
        kinds = ("bending", "torsion", "in-plane bending")
        count = dict.fromkeys(kinds, 0)
        out = []
        for j in range(self.modes.n_modes):
            kind = kinds[int(np.argmax(energy[:, j]))]
            count[kind] += 1
            n = count[kind]
            out.append(Coordinate(f"{_ORDINALS[n - 1] if n <= len(_ORDINALS) else n} {kind}"))
        return tuple(out)

    def strip_theory_gaf(self, k_values: Sequence[float], n_gauss: int = 6) -> np.ndarray:
        """Q(k) (nk, m, m) of the modes by Theodorsen strips (per unit dynamic pressure)."""
        return strip_gaf(self.model.component(Role.RIGHT_WING), self.nodes, self.modes.shapes,
                         k_values, self.c_ref, n_gauss)

    def doublet_lattice_gaf(self, k_values: Sequence[float],
                            density: LatticeDensity = LatticeDensity(), mach: float = 0.0
                            ) -> np.ndarray:
        """Q(k) (nk, m, m) of the modes by the doublet lattice, the root plane a symmetry
        plane (per unit dynamic pressure)."""
        lattice = build_lattice(model_planforms(self.model, density))
        motion = box_motion(lattice, beam_spline(lattice, self.nodes), self.modes.shapes)
        return modal_gaf(lattice, k_values, self.c_ref, motion, mach=mach,
                         symmetry=Symmetry.SYMMETRIC)


def cantilever_wing(model: AircraftModel, n_modes: int) -> CantileverWing:
    """The clamped wing of a cantilever model with its ``n_modes`` lowest modes."""
    if not model.is_cantilever:
        raise ValueError(f"{model.source}: not a cantilever model (a right wing alone)")
    stick = build_stick_model(model)
    wing = component_mesh(stick, Role.RIGHT_WING)
    return CantileverWing(model, wing.nodes, clamped_wing_modes(stick, n_modes))
