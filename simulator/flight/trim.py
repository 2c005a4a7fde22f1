"""Static aeroelastic trim of the free aircraft in steady level flight.

Unknowns: angle of attack alpha [rad] (= pitch attitude, level flight), symmetric elevon
deflection [rad] (trailing edge down positive), thrust [N], and the symmetric elastic
coordinates of the assembled aircraft (:func:`~simulator.substructure.aircraft.
symmetric_coordinates`); the rigid-body coordinates are zero, so the deformation is given in
the body axes of :mod:`simulator.substructure.aircraft` (origin at the undeformed centre of
gravity, attached to the centre body). Equations, solved together by Newton's method with a
finite-difference Jacobian and backtracking:

* balance: the resultant of the air loads, gravity (dead load, M g on the structure) and thrust
  (follower load of its centre-body node) has no x force, no z force and no pitching moment
  about the centre of gravity; for the nonlinear variant with the loads at the deformed
  positions (exact statics of the deformed free body);
* elasticity with inertia relief: M_er a + K eta + g(q) = Psi_e^T f, with a = M_rr^-1 F_r the
  rigid-body acceleration of the unbalanced load F_r (zero at trim) and g(q) the wing ROMs'
  nonlinear forces.

Variants (:class:`TrimVariant`): ``NONLINEAR_ROM``, the CMS assembly with the nonlinear wing
ROMs under follower vortex-lattice loads on the deformed lattice; ``LINEAR_CMS``, the linear CMS
on the undeformed aircraft (lattice undeformed, the elastic rotations entering the downwash to
first order, loads in their undeformed directions and at the undeformed positions: a linear
static aeroelastic trim, Nastran SOL 144 style); ``RIGID``, the undeformed aircraft without
elastic coordinates. The full nonlinear FE reference is :mod:`simulator.flight.fe_trim`.

Axes. The angle of attack, the pitch attitude and the deformation are those of the body axes
(attached to the centre body at the undeformed cg). The aircraft's mean axes of the trimmed,
deformed structure (Tisserand; the frame in which the elastic displacement has no mass-weighted
mean translation or rotation) are pitched nose down relative to them, because the swept wings'
tips, aft of the cg, bend up: ``TrimState.mean_axes`` gives that rigid offset, and the angle of
attack in mean axes is ``alpha - mean_axes[4]``. The physical trim (elevon, thrust, deformed
shape, loads) is the same in either; only the reference of alpha and theta moves.

No trim (:class:`NoTrimError`, naming the speed): the converged angle of attack outside
[alpha_min, alpha_max] (the lattice has no stall), the elevon beyond its travel, or a negative
thrust. Non-convergence raises :class:`TrimNonConvergenceError`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from simulator.aero.aircraft_planforms import LatticeDensity
from simulator.aero.air_loads import DragPolar, SteadyAeroModel, air_load_state, steady_aero_model
from simulator.aero.lattice import Lattice
from simulator.aero.options import RigidBodyDof
from simulator.aero.planform import build_lattice, deform_lattice
from simulator.aero.spline import beam_spline, box_motion
from simulator.model.aircraft import AircraftModel, Role
from simulator.rom.model import NonlinearROM
from simulator.structure.inertia import mass_properties
from simulator.structure.rotation import exp_so3, log_so3
from simulator.structure.stick_model import StickModel, build_stick_model
from simulator.substructure.aircraft import (
    AssembledAircraft,
    assemble_aircraft,
    mean_axes_offset,
    rotate_nodal_loads,
    symmetric_coordinates,
)
from simulator.substructure.nonlinear_static import aircraft_state

from .condition import FlightCondition
from .fixed_lattice import FixedLattice, fixed_lattice, fixed_lattice_loads
from .loads import ThrustLine, resultant, thrust_line_of, thrust_loads, unit_gravity_loads
from .newton import NewtonFailure, newton_solve

__all__ = [
    "TrimVariant", "TrimLimits", "TrimSettings", "TrimModel", "TrimState", "NoTrimError",
    "TrimNonConvergenceError", "trim_model", "trim", "trimmed_lattice", "check_limits",
]

BALANCE = (RigidBodyDof.X, RigidBodyDof.Z, RigidBodyDof.PITCH)


class TrimVariant(Enum):
    NONLINEAR_ROM = "nonlinear_rom"
    LINEAR_CMS = "linear_cms"
    RIGID = "rigid"
    NONLINEAR_FE = "nonlinear_fe"


class NoTrimError(ValueError):
    """No level-flight trim within the limits at this speed."""


class TrimNonConvergenceError(RuntimeError):
    """The trim iteration did not converge."""


@dataclass(frozen=True)
class TrimLimits:
    """alpha_min, alpha_max [rad]: the lattice has no stall; a thin reflexed section at
    Re ~ 5e5 stalls at about 10-12 deg, hence 12 deg. elevon_max [rad]: symmetric travel; the
    small-angle flap normalwash is no longer linear beyond about 20 deg."""

    alpha_min: float = np.radians(-6.0)
    alpha_max: float = np.radians(12.0)
    elevon_max: float = np.radians(20.0)

    def __post_init__(self) -> None:
        lo, hi, d = (float(np.degrees(v)) for v in (self.alpha_min, self.alpha_max, self.elevon_max))
        if not -30.0 <= lo < hi <= 30.0:
            raise ValueError(f"trim limits: angle of attack range [{lo:g}, {hi:g}] deg must be increasing within [-30, 30] deg")
        if not 0.0 < d <= 30.0:
            raise ValueError(f"trim limits: elevon_max {d:g} deg outside (0, 30] deg")


@dataclass(frozen=True)
class TrimSettings:
    """drag: the polar of the x balance (default :func:`default_polar`); thrust: its line
    (default through the pusher motor, :func:`~simulator.flight.loads.thrust_line_of`);
    lattice: box density; tol: balance and elastic residuals relative to the weight (and
    weight times reference chord for the moment); max_iter: Newton iterations."""

    drag: DragPolar | None = None
    thrust: ThrustLine | None = None
    lattice: LatticeDensity = LatticeDensity()
    limits: TrimLimits = TrimLimits()
    tol: float = 1e-10
    max_iter: int = 25

    def __post_init__(self) -> None:
        if not 1e-14 <= self.tol <= 1e-3:
            raise ValueError(f"trim settings: tol {self.tol:g} outside [1e-14, 1e-3]")
        if not 1 <= self.max_iter <= 200:
            raise ValueError(f"trim settings: max_iter {self.max_iter} outside [1, 200]")


def default_polar(model: AircraftModel) -> DragPolar:
    """C_D = 0.015 + C_L^2 / (pi 0.9 AR): design estimates for a small flying wing at
    Re ~ 5e5 (section profile drag ~0.010 plus centre body and motor; span efficiency of a
    tapered wing with washout). No polar is published with the seed paper; they set the
    thrust, and barely the angle of attack and the elevon."""
    ref = model.reference
    return DragPolar(cd0=0.015, oswald=0.9, aspect_ratio=ref.span**2 / ref.area)


@dataclass(frozen=True)
class TrimModel:
    """The state-independent set-up of the trim of one aircraft (see :func:`trim_model`)."""

    model: AircraftModel
    stick: StickModel
    aircraft: AssembledAircraft
    rom: NonlinearROM
    aero: SteadyAeroModel
    symmetric: np.ndarray          # (N, n_s) symmetric coordinates, x, z, pitch first
    gravity: np.ndarray            # (3, n_nodes, 6) nodal loads per m/s^2 along x, y, z
    thrust: np.ndarray             # (n_nodes, 6) nodal load per N of thrust
    elastic_downwash: np.ndarray   # (n_boxes, N) steady downwash per eta on the undeformed lattice
    undeformed: FixedLattice       # the undeformed lattice's loads set up once (linear and rigid)
    polar: DragPolar
    limits: TrimLimits
    mass: float
    tol: float
    max_iter: int

    @property
    def elastic(self) -> np.ndarray:
        """(N, n_s - 3) the symmetric elastic coordinates."""
        return self.symmetric[:, 3:]


def trim_model(model: AircraftModel, rom: NonlinearROM, settings: TrimSettings = TrimSettings(),
               stick: StickModel | None = None) -> TrimModel:
    """Assemble the free aircraft with the right wing's ROM basis (both wings) and set up loads."""
    stick = build_stick_model(model) if stick is None else stick
    aircraft = assemble_aircraft(stick, right_wing_basis=rom.basis)
    aero = steady_aero_model(model, stick, settings.lattice)
    line = aero.polyline
    lattice = build_lattice(aero.planforms)
    spline = beam_spline(lattice, stick.mesh.nodes[line], node_ids=line, n_nodes=stick.mesh.n_nodes)
    return TrimModel(
        model=model, stick=stick, aircraft=aircraft, rom=rom, aero=aero,
        symmetric=symmetric_coordinates(aircraft, stick),
        gravity=unit_gravity_loads(stick.mesh),
        thrust=thrust_loads(stick, settings.thrust or thrust_line_of(model)),
        elastic_downwash=-box_motion(lattice, spline, aircraft.recovery).slope,
        undeformed=fixed_lattice(aero, stick.mesh.nodes),
        polar=settings.drag or default_polar(model),
        limits=settings.limits, mass=mass_properties(stick.mesh).mass,
        tol=settings.tol, max_iter=settings.max_iter,
    )


@dataclass(frozen=True)
class TrimState:
    """A trimmed level-flight state.

    variant            : TrimVariant
    speed, density     : m/s, kg/m^3; dynamic_pressure [Pa]
    alpha, elevon      : rad (elevon trailing edge down positive)
    thrust             : N
    eta                : (N,) generalised coordinates, body axes (None for the FE reference)
    displacement       : (n_nodes, 3) m node translations in body axes
    rotation           : (n_nodes, 3, 3) node rotations
    lift_coefficient   : lattice lift / (q S)
    drag_coefficient   : drag / (q S)
    balance            : (6,) resultant force / W and moment / (W c_ref) about the cg, body axes
    elastic_residual   : elastic equations' residual relative to the weight's generalised force
    mean_axes          : (6,) rigid motion from the body axes to the mean axes (translation of
                         the cg [m], rotation [rad]): alpha in mean axes is alpha - mean_axes[4]
    iterations         : Newton iterations
    jacobian           : (n_x, n_x) the trim equations' last Jacobian estimate in the unknowns
                         (alpha, elevon, thrust, symmetric elastic); it starts the next trim
                         of a sweep (None for the FE reference)
    speed_derivative   : (n_x,) the unknowns' change per m/s from the seeding trim to this one
                         [per m/s]; the next trim of a sweep starts from the secant through
                         the two (None without a seed)
    """

    variant: TrimVariant
    speed: float
    density: float
    dynamic_pressure: float
    alpha: float
    elevon: float
    thrust: float
    eta: np.ndarray | None
    displacement: np.ndarray
    rotation: np.ndarray
    lift_coefficient: float
    drag_coefficient: float
    balance: np.ndarray
    elastic_residual: float
    mean_axes: np.ndarray
    iterations: int
    jacobian: np.ndarray | None = field(default=None, repr=False, compare=False)
    speed_derivative: np.ndarray | None = field(default=None, repr=False, compare=False)


def gravity_loads(tm: TrimModel, alpha: float, g: float) -> np.ndarray:
    """(n_nodes, 6) gravity at pitch attitude alpha (level flight), body axes."""
    return g * (np.sin(alpha) * tm.gravity[0] - np.cos(alpha) * tm.gravity[2])


def _state(tm: TrimModel, variant: TrimVariant, eta: np.ndarray):
    n = tm.stick.mesh.n_nodes
    if variant is TrimVariant.NONLINEAR_ROM:
        return aircraft_state(tm.aircraft, tm.stick, tm.rom, eta)
    u = (tm.aircraft.recovery @ eta).reshape(n, 6)
    return u[:, :3], exp_so3(u[:, 3:])


def _loads(tm, variant, cond, alpha, elevon, thrust, eta):
    """(total nodal loads, AirLoads, displacement, rotation, positions of the load balance)."""
    nodes = tm.stick.mesh.nodes
    disp, rot = _state(tm, variant, eta)
    q = cond.dynamic_pressure
    if variant is TrimVariant.NONLINEAR_ROM:
        air = air_load_state(tm.aero, nodes, disp, rot, alpha, q, elevon=elevon, drag=tm.polar)
        f_thrust = rotate_nodal_loads(rot, thrust * tm.thrust)
        positions = nodes + disp
    else:
        w = None if variant is TrimVariant.RIGID else tm.elastic_downwash @ eta
        air = fixed_lattice_loads(tm.undeformed, tm.aero, alpha, q, elevon=elevon, drag=tm.polar,
                                  downwash_increment=w)
        f_thrust = thrust * tm.thrust
        positions = nodes
    total = air.nodal + gravity_loads(tm, alpha, cond.gravity) + f_thrust
    return total, air, disp, rot, positions


def _equations(tm: TrimModel, variant: TrimVariant, cond: FlightCondition, x: np.ndarray):
    """Scaled residuals (balance (3), elastic (n_s - 3)) and the pieces of the state."""
    alpha, elevon, thrust = x[:3]
    eta = tm.elastic @ x[3:] if variant is not TrimVariant.RIGID else np.zeros(tm.aircraft.n_coordinates)
    total, air, disp, rot, positions = _loads(tm, variant, cond, alpha, elevon, thrust, eta)
    weight = tm.mass * cond.gravity
    scale = np.array([weight] * 3 + [weight * tm.model.reference.chord] * 3)
    rigid = resultant(positions, total, tm.aircraft.reference_point)
    balance = rigid / scale
    if variant is TrimVariant.RIGID:
        return balance[[d.index for d in BALANCE]], (eta, air, disp, rot, balance, 0.0)
    ac = tm.aircraft
    accel = np.linalg.solve(ac.mass[:6, :6], rigid)
    force = ac.stiffness @ eta + ac.mass[:, :6] @ accel - ac.recovery.T @ total.ravel()
    if variant is TrimVariant.NONLINEAR_ROM:
        for idx in ac.wing_coordinates.values():
            force[idx] += tm.rom.internal_force(eta[idx]) - tm.rom.E1 @ eta[idx]
    elastic = tm.elastic.T @ force / _generalised_weight(tm, cond)
    return np.concatenate([balance[[d.index for d in BALANCE]], elastic]), (
        eta, air, disp, rot, balance, float(np.abs(elastic).max()))


def _generalised_weight(tm: TrimModel, cond: FlightCondition) -> float:
    """Norm of the weight's symmetric elastic generalised force: the scale of the elastic residuals."""
    return float(np.linalg.norm(tm.elastic.T @ tm.aircraft.recovery.T @ tm.gravity[2].ravel()) * cond.gravity)


def check_limits(limits: TrimLimits, speed: float, alpha: float, elevon: float, thrust: float) -> None:
    """Raise :class:`NoTrimError` naming the speed if a trim is outside the limits."""
    where = f"no level-flight trim at {speed:g} m/s"
    if not limits.alpha_min <= alpha <= limits.alpha_max:
        raise NoTrimError(
            f"{where}: angle of attack {np.degrees(alpha):.2f} deg outside "
            f"[{np.degrees(limits.alpha_min):g}, {np.degrees(limits.alpha_max):g}] deg (the lattice has no stall)")
    if abs(elevon) > limits.elevon_max:
        raise NoTrimError(f"{where}: elevon {np.degrees(elevon):.2f} deg beyond its travel +-{np.degrees(limits.elevon_max):g} deg")
    if thrust < 0.0:
        raise NoTrimError(f"{where}: thrust {thrust:.3g} N negative")


def trim(tm: TrimModel, condition: FlightCondition, variant: TrimVariant = TrimVariant.NONLINEAR_ROM,
         initial: TrimState | None = None) -> TrimState:
    """Trim in level flight at ``condition``; ``initial`` (a trim of the same model, e.g. at a
    nearby speed) seeds the iteration, else the rigid trim does."""
    if variant is TrimVariant.NONLINEAR_FE:
        raise ValueError("trim: the FE reference is simulator.flight.fe_trim.trim_fe")
    weight = tm.mass * condition.gravity
    lim = tm.limits

    k_sym = np.einsum("ij,ik,kj->j", tm.elastic, tm.aircraft.stiffness, tm.elastic)
    elastic_steps = 1e-6 * _generalised_weight(tm, condition) / k_sym

    last: dict = {}    # the latest evaluation: the converged root is the last point evaluated

    def equations(var, x):
        last.update(variant=var, x=x.copy(), out=_equations(tm, var, condition, x))
        return last["out"][0]

    def solve(var, x0, jacobian=None):
        steps = np.concatenate([[1e-7, 1e-7, 1e-7 * weight], elastic_steps[: len(x0) - 3]])
        try:
            sol = newton_solve(lambda x: equations(var, x), x0, steps, tol=tm.tol,
                               max_iter=tm.max_iter, guard=lambda x: _runaway(lim, condition.speed, x),
                               jacobian=jacobian)
        except NewtonFailure as exc:
            raise TrimNonConvergenceError(f"{var.value} trim at {condition.speed:g} m/s: {exc}") from exc
        return sol.x, sol.iterations, sol.jacobian

    if initial is not None and initial.eta is not None and variant is not TrimVariant.RIGID:
        xi = np.linalg.lstsq(tm.elastic, initial.eta, rcond=None)[0]
        x0 = np.concatenate([[initial.alpha, initial.elevon, initial.thrust], xi])
        same = initial.variant is variant
        seed = initial.jacobian if same and initial.jacobian is not None and initial.jacobian.shape == (x0.size,) * 2 else None
        dv = condition.speed - initial.speed
        slope = initial.speed_derivative if same else None
        start = x0 if slope is None or slope.shape != x0.shape else x0 + dv * slope   # secant predictor
        x, iterations, jac = solve(variant, start, seed)
        derivative = (x - x0) / dv if dv != 0.0 else None
    else:  # rigid trim, then the linear one, then (nonlinear) the one asked for
        derivative = None
        x, iterations, jac = solve(TrimVariant.RIGID, np.array([np.radians(3.0), 0.0, 0.05 * weight]))
        for stage in (TrimVariant.LINEAR_CMS, TrimVariant.NONLINEAR_ROM):
            if variant is TrimVariant.RIGID:
                break
            if len(x) == 3:
                x = np.concatenate([x, np.zeros(tm.elastic.shape[1])])
            x, it, jac = solve(stage, x)
            iterations += it
            if stage is variant:
                break
    check_limits(lim, condition.speed, *x[:3])
    same = last.get("variant") is variant and np.array_equal(last["x"], x)
    _, (eta, air, disp, rot, balance, elastic) = last["out"] if same else _equations(tm, variant, condition, x)
    qs = condition.dynamic_pressure * tm.model.reference.area
    u = np.concatenate([disp, log_so3(rot)], axis=1)
    return TrimState(
        variant=variant, speed=condition.speed, density=condition.density,
        dynamic_pressure=condition.dynamic_pressure, alpha=float(x[0]), elevon=float(x[1]),
        thrust=float(x[2]), eta=eta, displacement=disp, rotation=rot,
        lift_coefficient=air.lift / qs, drag_coefficient=air.drag / qs, balance=balance,
        elastic_residual=elastic, mean_axes=mean_axes_offset(tm.stick, u, tm.aircraft.reference_point),
        iterations=iterations, jacobian=jac, speed_derivative=derivative,
    )


def _runaway(limits: TrimLimits, speed: float, x: np.ndarray) -> None:
    """Stop early when the iteration leaves the region where the lattice means anything."""
    if abs(x[0]) > 2.5 * limits.alpha_max:
        raise NoTrimError(f"no level-flight trim at {speed:g} m/s: the iteration needs an angle of attack of "
                          f"{np.degrees(x[0]):.1f} deg, beyond {np.degrees(limits.alpha_max):g} deg (the lattice has no stall)")
    if abs(x[1]) > 2.5 * limits.elevon_max:
        raise NoTrimError(f"no level-flight trim at {speed:g} m/s: the iteration needs an elevon of "
                          f"{np.degrees(x[1]):.1f} deg, beyond its travel +-{np.degrees(limits.elevon_max):g} deg")


def trimmed_lattice(tm: TrimModel, state: TrimState) -> Lattice:
    """The lattice of a trimmed state: deformed for the nonlinear variants, the undeformed one
    for the linear and rigid trims (which are linearised about the undeformed aircraft). The
    elevon deflection is in the downwash, not in the geometry."""
    if state.variant in (TrimVariant.LINEAR_CMS, TrimVariant.RIGID):
        return build_lattice(tm.aero.planforms)
    line = tm.aero.polyline
    return deform_lattice(tm.aero.planforms, tm.stick.mesh.nodes[line], state.displacement[line],
                          state.rotation[line], grids=tm.aero.grids)


def tip_deflection(tm: TrimModel, state: TrimState, role: Role = Role.RIGHT_WING) -> float:
    """Vertical displacement [m] of the wing tip relative to its root, body axes."""
    nodes = tm.stick.component_nodes[role]
    return float(state.displacement[nodes[-1], 2] - state.displacement[nodes[0], 2])
