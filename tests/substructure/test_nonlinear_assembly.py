"""The nonlinear assembled aircraft (CMS with the wing ROMs, Eq. 16-19) under a 1 g lift
distribution against the full nonlinear corotational FE of the whole stick model (the independent
reference), both with the vortex-lattice lift applied as follower loads and the aircraft held at
the middle of its centre body: right-wing tip deflection, twist and foreshortening within 2 %."""

import numpy as np
import pytest

from simulator.aero.air_loads import lift_distribution
from simulator.model.aircraft import Role
from simulator.rom.response import tip_response, wing_axes
from simulator.structure.assembly import Constraints
from simulator.structure.inertia import mass_properties
from simulator.structure.statics import StaticLoad, solve_static
from simulator.structure.stick_model import component_mesh
from simulator.substructure.aircraft import assemble_aircraft
from simulator.substructure.nonlinear_static import solve_aircraft_static


@pytest.fixture(scope="module")
def one_g(flying_wing, flying_wing_rom):
    model, stick = flying_wing
    weight = mass_properties(stick.mesh).mass * 9.80665
    lift = lift_distribution(model, stick, weight)
    centre = stick.component_nodes[Role.CENTRE_BODY]
    held = Constraints.clamped(stick.mesh, centre[len(centre) // 2])
    fe = solve_static(stick.mesh, held, StaticLoad(follower=lift))
    aircraft = assemble_aircraft(stick, right_wing_basis=flying_wing_rom.basis, held=True)
    rom = solve_aircraft_static(aircraft, stick, flying_wing_rom, lift)
    linear = solve_aircraft_static(aircraft, stick, flying_wing_rom, lift, nonlinear=False)
    wing = component_mesh(stick, Role.RIGHT_WING)
    axes = wing_axes(wing, Constraints.clamped(wing, 0).fixed)
    nodes = stick.component_nodes[Role.RIGHT_WING]

    def tip(s):
        return tip_response(axes, s.displacement[nodes], s.rotation[nodes])

    return axes, tip(fe), tip(rom), tip(linear)


def test_one_g_tip_deflection_of_assembled_rom_aircraft_within_2_percent_of_full_fe(one_g):
    axes, fe, rom, _ = one_g
    # a real 1 g deflection: 3.5-4.4 % of the span on the calibrated reference wing (its model file)
    assert 0.02 < fe.deflection / axes.semispan < 0.25
    assert rom.deflection == pytest.approx(fe.deflection, rel=0.02)


def test_one_g_tip_twist_within_2_percent_of_full_fe(one_g):
    _, fe, rom, _ = one_g
    assert rom.twist == pytest.approx(fe.twist, rel=0.02)


def test_one_g_tip_foreshortening_within_2_percent_of_full_fe(one_g):
    """The wing's deformation turns with its root: the centre body's slope at the root moves the
    bent wing's tip inboard by slope x tip deflection (4.7 % of the foreshortening at 1 g here,
    so a small-rotation composition of root motion and wing deflection fails this test)."""
    _, fe, rom, _ = one_g
    assert rom.foreshortening == pytest.approx(fe.foreshortening, rel=0.02)


def test_linear_assembly_has_no_foreshortening(one_g):
    """Why the nonlinear terms are there: the linear model keeps the tip at its span station."""
    _, fe, _, linear = one_g
    assert abs(linear.foreshortening) < 0.01 * fe.foreshortening
