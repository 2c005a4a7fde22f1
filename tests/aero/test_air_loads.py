"""Steady loads of the deformed aircraft carried to the beam nodes: the nodal loads have the
same resultant force and moment as the box forces of the vortex lattice (statics of the rigid-arm
spline), and a deformed wing's lattice follows its beam. The section camber and the elevons
against thin-airfoil theory (Glauert), the drag polar's x force."""

import dataclasses

import numpy as np
import pytest

from simulator.aero.aircraft_planforms import LatticeDensity
from simulator.aero.air_loads import (
    Camber,
    DragPolar,
    SteadyAeroModel,
    air_load_state,
    air_loads,
    camber_incidence,
    elevon_downwash,
    planform_incidence,
    steady_aero_model,
    wing_test_load,
)
from simulator.aero.planform import build_lattice, deform_lattice, rectangular_wing
from simulator.aero.vlm import freestream_downwash, steady_loads, steady_pressure
from simulator.model.aircraft import Airfoil, ControlSurface, Role
from simulator.model.toml_io import load_model
from simulator.structure.inertia import mass_properties
from simulator.structure.rotation import exp_so3
from simulator.structure.stick_model import build_stick_model

COARSE = LatticeDensity(boxes_per_metre=8.0, n_chord=4)


@pytest.fixture(scope="module")
def setup():
    model = load_model()
    stick = build_stick_model(model)
    return model, stick, steady_aero_model(model, stick, COARSE)


def _bent_state(stick):
    n = stick.mesh.n_nodes
    y = stick.mesh.nodes[:, 1]
    s = np.clip((np.abs(y) - 0.3) / 2.1, 0.0, None)
    u = np.zeros((n, 3))
    u[:, 2] = 0.3 * s**2
    theta = np.zeros((n, 3))
    theta[:, 0] = np.sign(y) * 0.6 * s  # bending slope (about x, + on the right wing)
    theta[:, 1] = -0.03 * s  # nose-down twist
    return u, exp_so3(theta)


def test_nodal_loads_keep_resultant_force_and_moment(setup):
    model, stick, aero = setup
    u, rot = _bent_state(stick)
    alpha, q = np.radians(4.0), 250.0
    loads = air_loads(aero, stick.mesh.nodes, u, rot, alpha, q)
    line = aero.polyline
    lattice = deform_lattice(aero.planforms, stick.mesh.nodes[line], u[line], rot[line])
    boxes = steady_loads(lattice, freestream_downwash(lattice, alpha, incidence=aero.incidence),
                         dynamic_pressure=q, alpha=alpha)
    np.testing.assert_allclose(loads[:, :3].sum(0), boxes.force, rtol=1e-10, atol=1e-9)
    deformed = stick.mesh.nodes + u
    moment = np.cross(deformed, loads[:, :3]).sum(0) + loads[:, 3:].sum(0)
    box_moment = np.cross(lattice.load_point, boxes.forces).sum(0)
    np.testing.assert_allclose(moment, box_moment, rtol=1e-9, atol=1e-8)
    # symmetric flight: no side force, no rolling moment
    assert abs(loads[:, 1].sum()) < 1e-9 * abs(loads[:, 2].sum())
    assert boxes.force[2] > 0


def test_wing_test_load_is_the_right_half_in_node_frames(setup):
    model, stick, _ = setup
    f_air = wing_test_load(model, alpha=np.radians(5.0), density=COARSE)  # the ROM's identification family
    aero = steady_aero_model(model, stick, COARSE, camber=Camber.ZERO_LIFT_ANGLE)
    right = stick.component_nodes[Role.RIGHT_WING]
    zero = f_air(np.zeros((len(right), 6)))
    n = stick.mesh.n_nodes
    full = air_loads(aero, stick.mesh.nodes, np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1)),
                     np.radians(5.0), 1.0)
    np.testing.assert_allclose(zero, full[right], rtol=1e-12, atol=1e-14)
    # a twisted shape (nose up at the tip) carries more lift than the undeformed wing
    shape = np.zeros((len(right), 6))
    shape[:, 4] = np.radians(2.0) * np.linspace(0.0, 1.0, len(right))
    assert f_air(shape)[:, 2].sum() > 1.05 * zero[:, 2].sum()


def _rectangular_wing_with_flap(aspect_ratio, n_span, n_chord, hinge=0.75):
    span = float(aspect_ratio)  # unit chord
    planform = dataclasses.replace(
        rectangular_wing(span, 1.0, n_span, n_chord),
        control_surfaces=(ControlSurface("flap", hinge, -span, span),),
    )
    aero = SteadyAeroModel(planforms=(planform,), polyline=np.arange(2), incidence=np.zeros(1),
                           n_nodes=2, elevons=("flap",), area=span)
    return planform, aero, build_lattice(planform)


def test_flap_effectiveness_converges_to_glauerts_thin_airfoil_value():
    """Glauert (thin-airfoil theory): a plain flap of chord fraction E changes the zero-lift angle
    by -tau delta, tau = 1 - (theta_h - sin theta_h) / pi, cos theta_h = 2 E - 1 (0.609 for
    E = 0.25). In lifting-line theory a full-span flap on an untwisted rectangular wing acts as
    the same change of zero-lift angle, so CL_delta / CL_alpha = tau at any aspect ratio; at
    AR 40 the lifting-surface correction is below 1 %. The lattice converges as 1 / (boxes on
    the flap) (the hinge-line singularity): the error halves with each doubling and is below
    2.5 % with 4 flap boxes."""
    theta = np.arccos(2 * 0.25 - 1)
    tau = 1 - (theta - np.sin(theta)) / np.pi
    errors = []
    for n_chord in (4, 8, 16):
        _, aero, lattice = _rectangular_wing_with_flap(40, 80, n_chord)
        area = lattice.area
        cl_alpha = np.sum(steady_pressure(lattice, lattice.normal[:, 2]) * area)
        cl_delta = np.sum(steady_pressure(lattice, elevon_downwash(aero, lattice)) * area)
        errors.append(cl_delta / cl_alpha / tau - 1.0)
    assert errors[0] < errors[1] < errors[2] < 0.0
    assert errors[1] == pytest.approx(errors[0] / 2, rel=0.1)
    assert abs(errors[2]) < 0.025
    assert abs(2 * errors[2] - errors[1]) < 0.01  # Richardson extrapolation to infinitely many boxes


def test_camber_gives_the_section_zero_lift_angle_and_moment():
    """Thin-airfoil camber line of the model's section (alpha_0 = -1 deg, cm0 = 0.01): on an
    AR 40 rectangular wing (lifting line: wing zero-lift angle and zero-lift moment equal the
    section's for an untwisted wing) the lattice gives alpha_0 within 0.5 % and the
    quarter-chord moment within 2 % (measured -0.2 % and +0.6 %; the lifting-surface
    correction scales with 1/AR)."""
    airfoil = Airfoil(zero_lift_alpha=np.radians(-1.0), cm0=0.01)
    planform, _, lattice = _rectangular_wing_with_flap(40, 80, 16)
    incidence = planform_incidence(planform, airfoil)
    area = lattice.area
    cl_alpha = np.sum(steady_pressure(lattice, lattice.normal[:, 2]) * area) / area.sum()
    dcp = steady_pressure(lattice, incidence)
    alpha_0 = -np.sum(dcp * area) / area.sum() / cl_alpha
    cm_quarter = np.sum(-(lattice.load_point[:, 0] - 0.25) * dcp * area) / area.sum()  # unit chord
    assert alpha_0 == pytest.approx(airfoil.zero_lift_alpha, rel=0.005)
    assert cm_quarter == pytest.approx(airfoil.cm0, rel=0.02)
    # the camber line's two closed-form properties (Abbott & von Doenhoff Eq. 4.21, 4.27)
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, 20001)))
    slope = -camber_incidence(airfoil, x)
    th = np.linspace(0, np.pi, 20001)
    assert -np.trapezoid(slope * (np.cos(th) - 1), th) / np.pi == pytest.approx(airfoil.zero_lift_alpha, rel=1e-6)
    a1 = 2 / np.pi * np.trapezoid(slope * np.cos(th), th)
    a2 = 2 / np.pi * np.trapezoid(slope * np.cos(2 * th), th)
    assert np.pi / 4 * (a2 - a1) == pytest.approx(airfoil.cm0, rel=1e-6)


def test_drag_polar_sets_the_force_along_the_stream_and_keeps_the_lift(setup):
    """With a polar, the resultant along the free stream is q S C_D(C_L) exactly and the lift
    (normal to the stream) is the lattice's; the symmetric elevons (trailing edge down) add lift
    and a nose-down moment about the aircraft's centre of gravity, equally on both wings."""
    model, stick, aero = setup
    n = stick.mesh.n_nodes
    zero, eye = np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1))
    alpha, q = np.radians(4.0), 300.0
    polar = DragPolar(cd0=0.015, oswald=0.9, aspect_ratio=model.reference.span**2 / model.reference.area)
    plain = air_load_state(aero, stick.mesh.nodes, zero, eye, alpha, q)
    with_drag = air_load_state(aero, stick.mesh.nodes, zero, eye, alpha, q, drag=polar)
    cl = plain.lift / (q * aero.area)
    stream = np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    assert with_drag.lift == pytest.approx(plain.lift, rel=1e-12)
    assert with_drag.nodal[:, :3].sum(0) @ stream == pytest.approx(q * aero.area * polar.coefficient(cl), rel=1e-10)
    down = air_load_state(aero, stick.mesh.nodes, zero, eye, alpha, q, elevon=np.radians(5.0))
    cg = mass_properties(stick.mesh).cg
    moment = lambda loads: (np.cross(stick.mesh.nodes - cg, loads[:, :3]) + loads[:, 3:]).sum(0)[1]  # noqa: E731
    assert down.lift > plain.lift and moment(down.nodal) < moment(plain.nodal)
    added = down.nodal - plain.nodal
    right, left = stick.component_nodes[Role.RIGHT_WING], stick.component_nodes[Role.LEFT_WING]
    np.testing.assert_allclose(added[left[1:], 2], added[right[1:], 2], rtol=1e-9, atol=1e-9 * np.abs(added).max())
