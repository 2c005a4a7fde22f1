"""Static aeroelastic trim of the free flying wing in level flight.

References: the statics of the free body (forces and moments of the air loads, gravity and
thrust balance to 1e-6 of the weight, and of the weight times the reference chord for the
moment; in wind axes lift + T sin(alpha) = W and drag = T cos(alpha)); the structure's own
equilibrium equations; a hand calculation of the rigid trim from the lattice's aerodynamic
derivatives (CL = W / (q S), Cm_cg = 0); the trim of the full nonlinear FE model (the
corotational beam under the same loads) for the ROM trim."""

import numpy as np
import pytest

from simulator.aero.air_loads import air_load_state, elevon_downwash
from simulator.aero.planform import build_lattice
from simulator.aero.vlm import freestream_downwash, steady_loads
from simulator.flight.condition import FlightCondition
from simulator.flight.fe_trim import held_node, trim_fe
from simulator.flight.loads import resultant, unit_gravity_loads
from simulator.flight.trim import (
    NoTrimError,
    TrimLimits,
    TrimSettings,
    TrimVariant,
    tip_deflection,
    trim,
    trim_model,
    trimmed_lattice,
)
from simulator.structure.inertia import mass_properties
from simulator.structure.rotation import log_so3
from simulator.substructure.aircraft import rotate_nodal_loads


@pytest.fixture(scope="module")
def tm(flying_wing, flying_wing_rom):
    model, stick = flying_wing
    return trim_model(model, flying_wing_rom, stick=stick)


def _balance(tm, state, condition):
    """Resultant (6,) of the state's loads recomputed from its variables, about the cg, scaled
    by the weight (forces) and weight times reference chord (moments)."""
    nodes = tm.stick.mesh.nodes
    linear = state.variant is TrimVariant.LINEAR_CMS
    n = len(nodes)
    disp, rot = (np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1))) if linear else (state.displacement, state.rotation)
    increment = tm.elastic_downwash @ state.eta if linear else None
    air = air_load_state(tm.aero, nodes, disp, rot, state.alpha, condition.dynamic_pressure, elevon=state.elevon,
                         drag=tm.polar, downwash_increment=increment).nodal
    g = condition.gravity
    unit = unit_gravity_loads(tm.stick.mesh)
    gravity = g * (np.sin(state.alpha) * unit[0] - np.cos(state.alpha) * unit[2])
    assert np.abs(unit[2][:, 2].sum() - mass_properties(tm.stick.mesh).mass) < 1e-9  # M g carries the mass
    thrust = rotate_nodal_loads(rot, state.thrust * tm.thrust)
    total = air + gravity + thrust
    weight = mass_properties(tm.stick.mesh).mass * g
    c = tm.model.reference.chord
    res = resultant(nodes + disp, total, tm.aircraft.reference_point)
    return res / np.array([weight] * 3 + [weight * c] * 3), total, weight


@pytest.mark.parametrize("speed", [20.0, 30.0, 40.0])
@pytest.mark.parametrize("variant", [TrimVariant.NONLINEAR_ROM, TrimVariant.LINEAR_CMS])
def test_trim_balances_forces_and_moments_and_the_structure(tm, speed, variant):
    condition = FlightCondition(speed)
    state = trim(tm, condition, variant)
    balance, total, weight = _balance(tm, state, condition)
    assert np.abs(balance).max() < 1e-6, balance
    # wind axes: lift + T sin(alpha) = W, drag = T cos(alpha)
    qs = condition.dynamic_pressure * tm.model.reference.area
    assert state.lift_coefficient * qs + state.thrust * np.sin(state.alpha) == pytest.approx(weight, abs=1e-6 * weight)
    assert state.drag_coefficient * qs == pytest.approx(state.thrust * np.cos(state.alpha), abs=1e-6 * weight)
    # the structure is in equilibrium (no rigid-body acceleration left: no inertia relief term)
    ac = tm.aircraft
    force = ac.stiffness @ state.eta - ac.recovery.T @ total.ravel()
    if variant is TrimVariant.NONLINEAR_ROM:
        for idx in ac.wing_coordinates.values():
            force[idx] += tm.rom.internal_force(state.eta[idx]) - tm.rom.E1 @ state.eta[idx]
    loads = np.abs(ac.recovery.T @ (unit_gravity_loads(tm.stick.mesh)[2] * condition.gravity).ravel())
    assert np.abs(force[ac.n_rigid:]).max() < 1e-6 * loads[ac.n_rigid:].max()
    # a real 1 g deflection: 1.5-4.5 % of the semispan on the calibrated reference wing
    assert 0.01 < tip_deflection(tm, state) / 2.1 < 0.25


def test_rigid_trim_against_the_hand_calculation(tm):
    """Hand calculation at 25 m/s from the lattice's derivatives (steady_loads on the undeformed
    lattice, differences of 1 deg): CL = W / (q S) and Cm about the cg = 0, two linear equations
    in alpha and elevon; thrust = q S C_D(CL). It leaves out the moment of the x forces (leading-
    edge suction, drag and thrust, acting up to 7 cm above or below the cg; ~0.05 N m here, 0.05
    deg of elevon), the thrust's lift share T sin(alpha) (0.3 % of W) and the lift direction's
    cos(alpha) (0.3 %): tolerances 0.05 deg on alpha, 0.1 deg on the elevon, 1 % on thrust."""
    condition = FlightCondition(25.0)
    model, props = tm.model, mass_properties(tm.stick.mesh)
    lattice = build_lattice(tm.aero.planforms)
    s, c = model.reference.area, model.reference.chord

    def coefficients(alpha, elevon):
        w = freestream_downwash(lattice, alpha, incidence=tm.aero.incidence) + elevon * elevon_downwash(tm.aero, lattice)
        loads = steady_loads(lattice, w, s_ref=s, c_ref=c, moment_reference=props.cg, alpha=alpha)
        return np.array([loads.cl, loads.cm])

    h = np.radians(1.0)
    c0 = coefficients(0.0, 0.0)
    derivatives = np.column_stack([(coefficients(h, 0.0) - c0) / h, (coefficients(0.0, h) - c0) / h])
    cl = props.mass * condition.gravity / (condition.dynamic_pressure * s)
    alpha, elevon = np.linalg.solve(derivatives, np.array([cl, 0.0]) - c0)
    state = trim(tm, condition, TrimVariant.RIGID)
    assert np.degrees(state.alpha) == pytest.approx(np.degrees(alpha), abs=0.05)
    assert np.degrees(state.elevon) == pytest.approx(np.degrees(elevon), abs=0.1)
    assert state.thrust == pytest.approx(condition.dynamic_pressure * s * tm.polar.coefficient(cl), rel=0.01)
    assert derivatives[1, 0] < 0.0  # statically stable in pitch


def test_no_trim_names_the_speed_and_the_limit(tm, flying_wing):
    with pytest.raises(NoTrimError, match=r"at 9 m/s: .*angle of attack .* \(the lattice has no stall\)"):
        trim(tm, FlightCondition(9.0), TrimVariant.RIGID)
    model, stick = flying_wing
    tight = trim_model(model, tm.rom, TrimSettings(limits=TrimLimits(elevon_max=np.radians(2.0))), stick=stick)
    with pytest.raises(NoTrimError, match=r"at 20 m/s: elevon .* beyond its travel"):
        trim(tight, FlightCondition(20.0), TrimVariant.RIGID)


def test_rom_trim_against_the_full_nonlinear_fe_trim(tm):
    """At 30 m/s. The FE model is held at the centre body's middle node, so its angle of attack
    is measured from that node's chord line: the ROM's is converted with that node's pitch
    rotation in body axes. Tolerances: the ROM's 2 % on the tip deflection (its 1 g
    specification), 0.05 deg on alpha and elevon (2 % of the elevon's range over 20-40 m/s),
    1e-4 on thrust (the same drag polar; measured: alpha 1e-4 deg, elevon 0.012 deg, tip
    0.15 %)."""
    condition = FlightCondition(30.0)
    rom = trim(tm, condition, TrimVariant.NONLINEAR_ROM)
    fe = trim_fe(tm, condition, rom)
    assert np.abs(fe.balance).max() < 1e-6
    pitch_of_held_node = log_so3(rom.rotation[held_node(tm)])[1]
    assert np.degrees(rom.alpha - pitch_of_held_node) == pytest.approx(np.degrees(fe.alpha), abs=0.05)
    assert np.degrees(rom.elevon) == pytest.approx(np.degrees(fe.elevon), abs=0.05)
    assert rom.thrust == pytest.approx(fe.thrust, rel=1e-4)
    assert tip_deflection(tm, rom) == pytest.approx(tip_deflection(tm, fe), rel=0.02)


def test_trimmed_lattice_follows_the_deformed_wing(tm):
    state = trim(tm, FlightCondition(25.0), TrimVariant.NONLINEAR_ROM)
    deformed = trimmed_lattice(tm, state)
    undeformed = build_lattice(tm.aero.planforms)
    tip = np.argmax(undeformed.centre[:, 1])
    rise = deformed.centre[tip, 2] - undeformed.centre[tip, 2]
    assert rise == pytest.approx(tip_deflection(tm, state), rel=0.1)
    assert deformed.n == undeformed.n
