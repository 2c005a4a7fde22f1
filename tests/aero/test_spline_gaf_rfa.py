"""Beam spline, generalised aerodynamic forces and Roger's rational function approximation."""

import numpy as np
import pytest

from simulator.aero import dlm, gaf, rfa, spline, vlm
from simulator.aero.options import RigidBodyDof, SplineInterpolation
from simulator.aero.planform import Planform, build_lattice, rectangular_wing

from .lattices import C_REF, SPAN

HEAVE_PITCH = (RigidBodyDof.Z, RigidBodyDof.PITCH)


@pytest.fixture(scope="module")
def wing():
    """Tapered, swept flying-wing-like planform with elevons, 24 x 4 boxes, and its beam."""
    le = np.array([[0.12, -2.4, 0.05], [0.0, 0.0, 0.0], [0.12, 2.4, 0.05]])
    ch = np.array([0.18, 0.36, 0.18])
    from simulator.aero.planform import ControlSurface
    pf = Planform(le, ch, twist=np.radians([-2.0, 0.0, -2.0]), twist_axis=0.3, n_span=(12, 12),
                  n_chord=4, control_surfaces=(ControlSurface("left", 0.75, -2.1, -1.2),
                                               ControlSurface("right", 0.75, 1.2, 2.1)))
    lat = build_lattice(pf)
    y = np.linspace(-2.4, 2.4, 17)
    c = np.interp(np.abs(y), [0.0, 2.4], [0.36, 0.18])
    x = np.interp(np.abs(y), [0.0, 2.4], [0.0, 0.12]) + 0.3 * c
    z = np.interp(np.abs(y), [0.0, 2.4], [0.0, 0.05])
    nodes = np.c_[x, y, z]
    return lat, nodes


def _rigid_dofs(nodes, t, th, ref):
    u = t + np.cross(th, nodes - ref)
    return np.hstack([u, np.repeat(th[None], nodes.shape[0], 0)]).ravel()


@pytest.mark.parametrize("interp", list(SplineInterpolation))
def test_spline_reproduces_rigid_motion(wing, interp):
    lat, nodes = wing
    sp = spline.beam_spline(lat, nodes, interp)
    ref = np.array([0.15, 0.0, 0.0])
    rb = spline.rigid_body_motion(lat, ref)
    modes = np.stack([_rigid_dofs(nodes, np.eye(6)[i, :3], np.eye(6)[i, 3:], ref)
                      for i in range(6)], axis=1)
    bm = spline.box_motion(lat, sp, modes)
    for a, b in ((bm.slope, rb.slope), (bm.normal_j, rb.normal_j), (bm.normal_k, rb.normal_k)):
        assert np.allclose(a, b, atol=1e-12)


def test_spline_in_global_dof_numbering(wing):
    lat, nodes = wing
    ids = np.arange(nodes.shape[0])[::-1] * 2 + 1          # odd global numbers, reversed
    sp_g = spline.beam_spline(lat, nodes, node_ids=ids, n_nodes=40)
    sp_l = spline.beam_spline(lat, nodes)
    U = np.random.default_rng(0).normal(size=sp_l.n_dof)
    Ug = np.zeros(6 * 40)
    Ug[(6 * ids[:, None] + np.arange(6)).ravel()] = U
    assert sp_g.n_dof == 240
    assert np.allclose(np.einsum("ikd,d->ik", sp_g.load, Ug),
                       np.einsum("ikd,d->ik", sp_l.load, U))


def test_pitch_and_heave_downwash_signs():
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 4, 2))
    m = spline.rigid_body_motion(lat, (0.0, 0.0, 0.0), HEAVE_PITCH)
    w = spline.downwash(m, 0.1, C_REF)
    assert np.allclose(w[:, 1].real, 1.0)                  # nose up: angle of attack +1
    assert np.allclose(w[:, 0], -1j * 2 * 0.1 / C_REF)      # heave up: w = -i omega/U h


def test_virtual_work_of_the_force_transfer(wing):
    """sum_j f_j . u_j(U) = F(f) . U for any nodal motion U and box forces f."""
    lat, nodes = wing
    rng = np.random.default_rng(3)
    for interp in SplineInterpolation:
        sp = spline.beam_spline(lat, nodes, interp)
        U = rng.normal(size=sp.n_dof)
        f = rng.normal(size=(lat.n, 3))
        u_boxes = np.einsum("ikd,d->ik", sp.load, U)
        F = spline.nodal_loads(sp, f)
        assert np.isclose(np.sum(f * u_boxes), F @ U, rtol=1e-12)
    # the aerodynamic box forces, q dcp A n, and the generalised force of a mode
    sp = spline.beam_spline(lat, nodes)
    dcp = rng.normal(size=lat.n)
    fb = spline.box_forces(lat, dcp, dynamic_pressure=80.0)
    mode = rng.normal(size=sp.n_dof)
    bm = spline.box_motion(lat, sp, mode)
    assert np.isclose(spline.nodal_loads(sp, fb) @ mode,
                      80.0 * np.sum(bm.normal_k[:, 0] * lat.area * dcp), rtol=1e-12)


def test_nodal_load_of_a_single_box_force_is_force_and_moment():
    lat = build_lattice(rectangular_wing(2.0, 0.5, 2, 1, full_span=False))
    nodes = np.array([[0.2, 0.0, 0.0], [0.2, 2.0, 0.0]])
    sp = spline.beam_spline(lat, nodes, SplineInterpolation.NEAREST)
    f = np.zeros((lat.n, 3))
    f[0] = [0.0, 0.0, 10.0]                           # box 0 (y = 0.5) -> node 0
    F = spline.nodal_loads(sp, f).reshape(2, 6)
    r = lat.load_point[0] - nodes[0]
    assert np.allclose(F[0, :3], f[0]) and np.allclose(F[0, 3:], np.cross(r, f[0]))
    assert np.allclose(F[1], 0.0)


def test_control_surface_motion(wing):
    lat, _ = wing
    m = spline.control_surface_motion(lat, "right")
    on = lat.control_surface == lat.control_surface_names.index("right")
    assert np.allclose(m.slope[~on], 0.0) and np.allclose(m.normal_j[~on], 0.0)
    w = spline.downwash(m, 0.0, C_REF)[:, 0].real
    assert np.all(w[on] > 0.99)                       # trailing edge down: more incidence
    assert np.all(m.normal_j[on, 0] < 0.0)            # the collocation points move down
    # the hinge line (leading edge of the first control-surface box) does not move
    first = on & (lat.chordwise == lat.chordwise[on].min())
    le_mid = 0.5 * (lat.corners[first, 0] + lat.corners[first, 3])
    assert np.all(np.abs(m.normal_k[first, 0]) < np.linalg.norm(lat.load_point[first] - le_mid,
                                                                  axis=1) * 1.01)


def test_gaf_rigid_modes_against_vortex_lattice():
    """k -> 0: Q[heave, pitch] = CLa S (lift per unit q per radian), Q[heave, heave] ~ -i (2k/c)
    CLa S (heave damping)."""
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 20, 4))
    m = spline.rigid_body_motion(lat, (0.25 * C_REF, 0.0, 0.0), HEAVE_PITCH)
    ks = [0.0, 1e-3]
    q = gaf.modal_gaf(lat, ks, C_REF, m, mach=0.2)
    cla_s = vlm.lift_slope(lat, 0.2) * lat.area.sum()
    assert np.isclose(q[0, 0, 1].real, cla_s, rtol=1e-10)
    assert abs(q[0, 0, 0]) < 1e-12
    assert np.isclose(q[1, 0, 0].imag, -2e-3 / C_REF * cla_s, rtol=2e-2)
    qq = dlm.downwash_to_pressure_matrices(lat, 0.2, ks, C_REF)
    q2 = gaf.generalized_aerodynamic_forces(qq, ks, C_REF, lat, m)
    assert np.allclose(q, q2, rtol=1e-12, atol=1e-14)


@pytest.fixture(scope="module")
def tabulated_gaf(wing):
    """GAF of heave, pitch, first symmetric bending and the elevons, k = 0 ... 1.2."""
    lat, nodes = wing
    sp = spline.beam_spline(lat, nodes)
    y = nodes[:, 1]
    bend = np.zeros((nodes.shape[0], 6))
    bend[:, 2] = (y / 2.4) ** 2                     # uz
    bend[:, 3] = 2 * y / 2.4 ** 2                   # rx = duz/dy
    mot = spline.stack_motions(spline.rigid_body_motion(lat, (0.15, 0, 0), HEAVE_PITCH),
                               spline.box_motion(lat, sp, bend.ravel()),
                               spline.control_surface_motion(lat, "right"))
    ks = np.array([0.0, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.2])
    return ks, gaf.modal_gaf(lat, ks, C_REF, mot, mach=0.1)


def test_roger_rfa_fit_and_stability(tabulated_gaf):
    """Four lag roots (Tiffany & Adams spread): the fit reproduces Q at the tabulated k within
    2.5 % (relative Frobenius at each k; observed max 1.7 %, at k = 0.1), exactly at k = 0;
    aero states stable.  (Geometric or linear spreads of four roots do no better here: 2.2 %,
    3.7 %; six Tiffany-Adams roots 1.2 %.)"""
    ks, q = tabulated_gaf
    fit = rfa.fit_roger(q, ks, C_REF, n_lags=4)
    assert fit.stable and np.all(fit.lag_roots > 0)
    assert fit.rel_error_k[0] < 1e-12
    assert fit.max_rel_error < 0.025, fit.rel_error_k
    assert np.allclose(fit.evaluate(ks), q, atol=0.025 * np.abs(q).max())
    assert fit.rel_error_element.shape == q.shape[1:]
    assert rfa.fit_roger(q, ks, C_REF, n_lags=6).max_rel_error < 0.015


def test_roger_realisation_matches_the_rational_function(tabulated_gaf):
    """Eq. 20: q[A0 xi + (c/2V) A1 xi' + (c/2V)^2 A2 xi'' + D x_a], x_a' = (2V/c) R x_a + E xi'
    has the transfer function Q(p), p = s c / (2V)."""
    ks, q = tabulated_gaf
    fit = rfa.fit_roger(q, ks, C_REF, n_lags=3)
    V = 25.0
    ax, bx, d = fit.aero_state_matrices(V)
    assert np.all(np.linalg.eigvals(ax).real < 0)
    for s in (0.3j * 2 * V / C_REF, (-0.2 + 0.7j) * 2 * V / C_REF):
        p = s * C_REF / (2 * V)
        xa = np.linalg.solve(s * np.eye(ax.shape[0]) - ax, bx * s)      # x_a per unit xi
        tf = fit.A0 + p * fit.A1 + p * p * fit.A2 + d @ xa
        assert np.allclose(tf, fit.evaluate_p(p)[0], rtol=1e-10, atol=1e-12)


def test_roger_fit_recovers_an_exact_rational_function():
    rng = np.random.default_rng(7)
    betas = np.array([0.1, 0.4, 0.9])
    mats = rng.normal(size=(6, 3, 3))
    ks = np.linspace(0.0, 1.0, 9)
    p = 1j * ks[:, None, None]
    q = mats[0] + mats[1] * p + mats[2] * p ** 2 + sum(
        mats[3 + i] * p / (p + b) for i, b in enumerate(betas))
    fit = rfa.fit_roger(q, ks, 1.0, lag_roots=betas)
    assert fit.max_rel_error < 1e-10
    assert np.allclose(fit.lags, mats[3:], atol=1e-8)
