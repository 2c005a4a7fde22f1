"""Frames of the static chain: the aircraft deforming under a growing 1 g lift.

The aircraft is held at its centre (a cantilever model at its root) and loaded by its
vortex-lattice lift distribution scaled to its weight (follower loads, as in ``flexwing run``),
times a load factor rising from 0 to 1. Each frame is a converged geometrically nonlinear FE
state (:func:`simulator.structure.statics.solve_static`, started from the previous one); its
lattice is rebuilt on the deformed beam (:func:`simulator.aero.planform.deform_lattice`, as the
steady air loads do) and drawn as a triangle mesh. The frame's "time" is the step count times a
fixed interval: a load sweep shown as a time history.

:func:`aircraft_frame` makes the frame of any structural state (an FE solution, a ROM's
recovered displacements) of a model's stick model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simulator.aero.aircraft_planforms import LatticeDensity
from simulator.aero.air_loads import SteadyAeroModel, lift_distribution, steady_aero_model
from simulator.aero.lattice import Lattice
from simulator.aero.planform import deform_lattice
from simulator.model.aircraft import AircraftModel, Role
from simulator.model.toml_io import load_model
from simulator.rom.response import tip_response, wing_axes
from simulator.structure.assembly import Constraints
from simulator.structure.inertia import mass_properties
from simulator.structure.statics import StaticLoad, StaticSolution, solve_static
from simulator.structure.stick_model import StickModel, build_stick_model, component_mesh

from .frames import Frame

G = 9.80665
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
MAX_FRAMES = 1000


def lattice_surface(lattice: Lattice) -> tuple[np.ndarray, np.ndarray]:
    """The boxes of ``lattice`` as a triangle mesh: vertices (m, 3) [m] -- the corner points of
    each surface's box grid, a corner shared by neighbouring boxes of a surface once -- and
    triangles (2 n_boxes, 3), each box split along its 1-3 diagonal (corners 1-2-3 and 1-3-4,
    normals up as the box's). Vertices are numbered by the grid (surface, spanwise edge,
    chordwise point), not by their positions, so every state of one lattice has the same mesh
    topology."""
    n_chord = int(lattice.chordwise.max()) + 2                  # chordwise points per edge, at most
    edge = np.empty(lattice.n, dtype=np.int64)
    first_edge = 0
    for sid in dict.fromkeys(lattice.surface_id.tolist()):     # surfaces in lattice order
        on = lattice.surface_id == sid
        strips = lattice.strip[on]
        edge[on] = strips - strips.min() + first_edge           # left edge of the box's strip
        first_edge += int(strips.max() - strips.min()) + 2
    c = lattice.chordwise
    key = np.column_stack([edge * n_chord + c, edge * n_chord + c + 1,
                           (edge + 1) * n_chord + c + 1, (edge + 1) * n_chord + c])
    ids, index = np.unique(key.ravel(), return_inverse=True)
    vertices = np.empty((len(ids), 3))
    vertices[index] = lattice.corners.reshape(-1, 3)
    quad = index.reshape(-1, 4)
    triangles = np.concatenate([quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]])
    return vertices, triangles


def beam_axes(stick: StickModel, positions: np.ndarray) -> tuple[tuple[str, ...], tuple[np.ndarray, ...]]:
    """Names and node positions (n_c, 3) [m] of each component's beam axis, from the stick
    model's node ``positions`` (n_nodes, 3)."""
    names = tuple(role.value for role in stick.roles)
    return names, tuple(positions[stick.component_nodes[role]] for role in stick.roles)


@dataclass(frozen=True)
class AircraftGeometry:
    """What turns a structural state of one model into a frame: its stick model and its steady
    aerodynamic model (planforms, the beam polyline the lattice follows)."""

    stick: StickModel
    aero: SteadyAeroModel


def aircraft_geometry(model: AircraftModel, density: LatticeDensity = LatticeDensity()) -> AircraftGeometry:
    """The geometry of ``model`` drawn with a lattice of ``density``."""
    stick = build_stick_model(model)
    return AircraftGeometry(stick, steady_aero_model(model, stick, density))


def aircraft_frame(geometry: AircraftGeometry, displacement: np.ndarray, rotation: np.ndarray, time: float,
                   scalars: dict[str, float] | None = None, body_position=(0.0, 0.0, 0.0),
                   body_attitude=IDENTITY) -> Frame:
    """The frame of a structural state, e.g. an FE solution or a ROM's recovered displacements.

    displacement : (n_nodes, 3) m    node translations of the stick model, body axes
    rotation     : (n_nodes, 3, 3)   node rotation matrices
    time         : s; scalars, body pose: as :class:`Frame`

    Beam axes: the deformed nodes of each component; surface: the lattice rebuilt on the
    deformed beam (:func:`simulator.aero.planform.deform_lattice`) as :func:`lattice_surface`.
    """
    stick, aero = geometry.stick, geometry.aero
    nodes = stick.mesh.nodes
    u = np.asarray(displacement, float).reshape(-1, 3)
    rot = np.asarray(rotation, float).reshape(-1, 3, 3)
    if u.shape[0] != stick.mesh.n_nodes or rot.shape[0] != stick.mesh.n_nodes:
        raise ValueError(f"displacement {u.shape} and rotation {rot.shape}: the stick model has "
                         f"{stick.mesh.n_nodes} nodes")
    line = aero.polyline
    lattice = deform_lattice(aero.planforms, nodes[line], u[line], rot[line], grids=aero.grids)
    vertices, triangles = lattice_surface(lattice)
    names, beams = beam_axes(stick, nodes + u)
    return Frame(time=time, body_position=body_position, body_attitude=body_attitude, beam_names=names,
                 beam_nodes=beams, surface_vertices=vertices, surface_triangles=triangles, scalars=scalars or {})


def _held(model: AircraftModel, stick: StickModel) -> Constraints:
    if model.is_cantilever:
        return Constraints.clamped(stick.mesh, stick.root_node(Role.RIGHT_WING))
    centre = stick.component_nodes[Role.CENTRE_BODY]
    return Constraints.clamped(stick.mesh, centre[len(centre) // 2])


def static_frames(model: AircraftModel | None = None, n_frames: int = 11, interval_s: float = 0.1,
                  density: LatticeDensity = LatticeDensity()) -> list[Frame]:
    """``n_frames`` frames of the aircraft under load factors ``k / (n_frames - 1)`` of its 1 g
    lift, ``interval_s`` [s] apart (the built-in flying wing when ``model`` is None).

    Scalars: ``load_factor`` [-] and the right-wing tip's ``tip_deflection_m``,
    ``tip_twist_rad`` and ``tip_foreshortening_m`` (:func:`simulator.rom.response.tip_response`).
    Body pose: identity (body axes are the model axes). NonConvergenceError from the FE solver
    is raised, not hidden.
    """
    if not 2 <= n_frames <= MAX_FRAMES:
        raise ValueError(f"n_frames = {n_frames} outside [2, {MAX_FRAMES}]")
    if not 0.0 < interval_s <= 3600.0:
        raise ValueError(f"interval_s = {interval_s} outside (0, 3600]")
    model = load_model() if model is None else model
    geometry = aircraft_geometry(model, density)
    stick = geometry.stick
    lift = lift_distribution(model, stick, mass_properties(stick.mesh).mass * G)
    held = _held(model, stick)
    wing = component_mesh(stick, Role.RIGHT_WING)
    axes = wing_axes(wing, Constraints.clamped(wing, 0).fixed)
    wing_nodes = stick.component_nodes[Role.RIGHT_WING]
    frames = []
    state = StaticSolution.undeformed(stick.mesh)
    for k in range(n_frames):
        factor = k / (n_frames - 1)
        if k:
            state = solve_static(stick.mesh, held, StaticLoad(follower=lift), load_factor=factor,
                                 n_steps=1, initial=state)
        tip = tip_response(axes, state.displacement[wing_nodes], state.rotation[wing_nodes])
        frames.append(aircraft_frame(geometry, state.displacement, state.rotation, k * interval_s, {
            "load_factor": factor, "tip_deflection_m": tip.deflection, "tip_twist_rad": tip.twist,
            "tip_foreshortening_m": tip.foreshortening}))
    return frames
