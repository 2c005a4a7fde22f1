"""Flutter of a cantilever wing about a statically preloaded state: a dead tip force.

For each tip force P (a list of them gives flutter speed and frequency against tip deflection,
as the studies of very flexible wings do):

1. the geometrically nonlinear static state of the wing clamped at its root under the dead
   force ``P e_z`` at its tip (:func:`simulator.structure.statics.solve_static`, corotational
   beam, load increments);
2. the wing's lowest modes about that state: the tangent stiffness (material + geometric
   stiffness of the stressed elements; a dead force has no load stiffness) and the mass on the
   deformed geometry (:func:`~simulator.structure.statics.tangent_modes`), mass-normalised;
3. their generalised aerodynamic forces by the doublet lattice on the deformed lifting surface
   (each chordwise section moved rigidly with the beam, :func:`simulator.aero.planform.deform_lattice`;
   the root plane a symmetry plane, the wall the wing is clamped to), splined to the deformed
   beam;
4. the Roger fit, the aeroelastic state matrix over the speed sweep at the given air density,
   tracked roots and the first flutter crossing (:mod:`simulator.stability.analysis`).

At zero force every stage is the unloaded cantilever's (:mod:`~simulator.stability.cantilever`).
Each force is an independent task of plain data (:func:`preload_point` of a
:class:`PreloadTask`), run through an :class:`~simulator.stability.executor.Executor`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from simulator.aero.aircraft_planforms import LatticeDensity, model_planforms
from simulator.aero.gaf import modal_gaf
from simulator.aero.options import Symmetry
from simulator.aero.planform import deform_lattice
from simulator.aero.rfa import fit_roger
from simulator.aero.spline import beam_spline, box_motion
from simulator.model.aircraft import Role
from simulator.model.toml_io import ModelError, decode_model_text, parse_model
from simulator.structure.assembly import Constraints
from simulator.structure.statics import StaticLoad, StaticSolution, solve_static, tangent_modes
from simulator.structure.stick_model import build_stick_model, component_mesh

from .analysis import state_space_stability
from .cantilever import CantileverWing
from .crossings import CrossingKind
from .executor import Executor, LocalExecutor

__all__ = ["PreloadSettings", "PreloadTask", "PreloadPoint", "preload_point", "preload_study",
           "tip_force_state"]


@dataclass(frozen=True)
class PreloadSettings:
    """density [kg/m^3]; n_modes: tangent modes kept; speed_min, speed_max [m/s], n_speeds: the
    sweep the flutter crossing is looked for in; lattice: doublet-lattice density; k_values:
    the GAF table (reduced frequencies on the reference chord) the Roger fit is made on;
    n_lags: Roger lags; n_steps: load increments of the static solve; static_tol: its
    residual relative to the load."""

    density: float = 1.225
    n_modes: int = 4
    speed_min: float = 50.0
    speed_max: float = 250.0
    n_speeds: int = 41
    lattice: LatticeDensity = LatticeDensity(4.0, 6)
    k_values: tuple[float, ...] = tuple(float(k) for k in np.linspace(0.0, 1.0, 21) ** 2)
    n_lags: int = 4
    n_steps: int = 10
    static_tol: float = 1e-10

    def __post_init__(self) -> None:
        if not 0.0 < self.density <= 2.0:
            raise ValueError(f"preload study: density {self.density} kg/m^3 outside (0, 2]")
        if not 2 <= self.n_modes <= 30:
            raise ValueError(f"preload study: n_modes = {self.n_modes} outside [2, 30]")
        if not 0.0 < self.speed_min < self.speed_max < 1000.0:
            raise ValueError(f"preload study: speeds [{self.speed_min}, {self.speed_max}] m/s must "
                             "satisfy 0 < speed_min < speed_max < 1000")
        if not 3 <= self.n_speeds <= 2000:
            raise ValueError(f"preload study: n_speeds = {self.n_speeds} outside [3, 2000]")
        k = np.asarray(self.k_values, dtype=float)
        if k.ndim != 1 or k.size < self.n_lags + 2 or k[0] != 0.0 or np.any(np.diff(k) <= 0.0):
            raise ValueError("preload study: k_values must ascend from 0 with at least n_lags + 2 "
                             f"values, got {self.k_values!r}")
        if not 1 <= self.n_lags <= 8:
            raise ValueError(f"preload study: n_lags = {self.n_lags} outside [1, 8]")
        if not 1 <= self.n_steps <= 1000:
            raise ValueError(f"preload study: n_steps = {self.n_steps} outside [1, 1000]")
        if not 0.0 < self.static_tol < 1e-3:
            raise ValueError(f"preload study: static_tol = {self.static_tol} outside (0, 1e-3)")

    @property
    def speeds(self) -> np.ndarray:
        return np.linspace(self.speed_min, self.speed_max, self.n_speeds)


@dataclass(frozen=True)
class PreloadTask:
    """One force of the study, plain data: the model's TOML text and its source name (for
    messages), the settings and the dead tip force [N] (+ up)."""

    model_text: str
    source: str
    settings: PreloadSettings
    tip_force: float


@dataclass(frozen=True)
class PreloadPoint:
    """One row of the study.

    tip_force          : N       dead, along +z
    tip_deflection     : m       tip node's z displacement
    semispan           : m       undeformed root-to-tip length of the beam
    frequencies_hz     : (n_modes,) tangent-mode frequencies about the loaded state
    flutter_speed      : m/s     first flutter crossing (None: none in the sweep)
    flutter_frequency  : Hz      its frequency (None with it)
    flutter_branch     : name of the branch that goes unstable (None with it)
    """

    tip_force: float
    tip_deflection: float
    semispan: float
    frequencies_hz: tuple[float, ...]
    flutter_speed: float | None
    flutter_frequency: float | None
    flutter_branch: str | None

    @property
    def deflection_ratio(self) -> float:
        """Tip deflection / semispan."""
        return self.tip_deflection / self.semispan

    def row(self) -> dict:
        return {"tip_force_N": self.tip_force, "tip_deflection_frac_semispan": self.deflection_ratio,
                "flutter_speed_m_s": self.flutter_speed, "flutter_frequency_hz": self.flutter_frequency,
                "flutter_branch": self.flutter_branch, "frequencies_hz": list(self.frequencies_hz)}


def tip_force_state(mesh, fixed: Constraints, tip_force: float, settings: PreloadSettings
                    ) -> tuple[StaticSolution, StaticLoad]:
    """The nonlinear static state of ``mesh`` (root clamped by ``fixed``, tip the last node)
    under the dead force ``tip_force e_z`` [N] at the tip, and that load."""
    dead = np.zeros((mesh.n_nodes, 6))
    dead[-1, 2] = tip_force
    load = StaticLoad(dead=dead)
    if tip_force == 0.0:
        return StaticSolution.undeformed(mesh), load
    return solve_static(mesh, fixed, load, n_steps=settings.n_steps, tol=settings.static_tol), load


def preload_point(task: PreloadTask) -> PreloadPoint:
    """The static state, tangent modes, deformed-lattice GAF and flutter of one tip force
    (module docstring).  A top-level function of plain data: it runs in any process."""
    s = task.settings
    model = parse_model(task.model_text, task.source)
    if not model.is_cantilever:
        raise ModelError(f"{task.source}: the preload study needs a cantilever model (a right wing "
                         "alone, clamped at its root)")
    wing = component_mesh(build_stick_model(model), Role.RIGHT_WING)
    fixed = Constraints.clamped(wing, 0)
    state, load = tip_force_state(wing, fixed, task.tip_force, s)
    modes = tangent_modes(wing, state, fixed, s.n_modes, load)
    if np.any(modes.eigenvalues <= 0.0):
        raise ValueError(f"{task.source}: tip force {task.tip_force} N: the loaded state is unstable "
                         f"(tangent eigenvalues {modes.eigenvalues[modes.eigenvalues <= 0.0]})")
    planforms = model_planforms(model, s.lattice)
    lattice = deform_lattice(planforms, wing.nodes, state.displacement, state.rotation)
    motion = box_motion(lattice, beam_spline(lattice, state.positions), modes.shapes)
    cantilever = CantileverWing(model, wing.nodes, modes)
    q = modal_gaf(lattice, s.k_values, cantilever.c_ref, motion, symmetry=Symmetry.SYMMETRIC)
    rfa = fit_roger(q, s.k_values, cantilever.c_ref, n_lags=s.n_lags)
    result = state_space_stability(cantilever.structure(), rfa, s.density, s.speeds,
                                   cantilever.coordinates())
    flutter = result.first(CrossingKind.FLUTTER)
    semispan = float(np.linalg.norm(wing.nodes[-1] - wing.nodes[0]))
    return PreloadPoint(
        float(task.tip_force), float(state.displacement[-1, 2]), semispan,
        tuple(float(f) for f in modes.frequencies),
        None if flutter is None else float(flutter.velocity),
        None if flutter is None else float(flutter.frequency / (2.0 * np.pi)),
        None if flutter is None else result.names[flutter.branch])


def preload_study(model_path: str | Path, tip_forces: Sequence[float],
                  settings: PreloadSettings = PreloadSettings(),
                  executor: Executor | None = None) -> tuple[PreloadPoint, ...]:
    """Flutter against the dead tip force, one :class:`PreloadPoint` per force (in the given
    order), each force a task of ``executor`` (default: serial in this process)."""
    path = Path(model_path)
    forces = [float(f) for f in tip_forces]
    if not forces or not all(np.isfinite(forces)):
        raise ValueError(f"preload study: tip forces {list(tip_forces)!r} must be a non-empty list of "
                         "finite numbers [N]")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read model file: {exc.strerror or exc}") from None
    text = decode_model_text(data, str(path))
    tasks = [PreloadTask(text, str(path), settings, f) for f in forces]
    return tuple((executor or LocalExecutor()).map(preload_point, tasks))

