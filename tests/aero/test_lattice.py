"""Box lattice: geometry conventions, planform generation, control surfaces, deformation."""

import numpy as np
from scipy.spatial.transform import Rotation

from simulator.aero.lattice import (
    Lattice,
    mirror_permutation,
    panelaero_aerogrid,
)
from simulator.aero.planform import (
    ControlSurface,
    Planform,
    build_lattice,
    deform_lattice,
    rectangular_wing,
)

from .lattices import C_REF, SPAN


def test_box_points_and_corner_order():
    """Corner order 1 (LE, left), 2 (TE, left), 3 (TE, right), 4 (LE, right); normal up."""
    c = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, 1.0, 0.0]]])
    lat = Lattice(c, [0], [-1], [0], [0])
    assert np.allclose(lat.doublet_left, [[0.5, 0.0, 0.0]])
    assert np.allclose(lat.doublet_right, [[0.5, 1.0, 0.0]])
    assert np.allclose(lat.doublet, [[0.5, 0.5, 0.0]])
    assert np.allclose(lat.collocation, [[1.5, 0.5, 0.0]])
    assert np.allclose(lat.normal, [[0.0, 0.0, 1.0]])
    assert np.allclose(lat.area, 2.0) and np.allclose(lat.chord, 2.0)
    assert np.allclose(lat.span_width, 1.0)


def test_rectangular_wing_totals():
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 40, 6))
    assert lat.n == 240
    assert np.isclose(lat.area.sum(), SPAN * C_REF)
    assert np.allclose(lat.normal, [0.0, 0.0, 1.0])
    assert np.all(np.diff(lat.collocation[::6, 1]) > 0)         # strips left -> right
    grid = panelaero_aerogrid(lat)
    assert set(grid) == {"offset_P1", "offset_P3", "offset_l", "offset_j", "offset_k", "N",
                         "A", "l", "n"}


def test_dihedral_normals():
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 10, 2, dihedral=np.radians(10.0)))
    left = lat.collocation[:, 1] < 0
    s, c = np.sin(np.radians(10.0)), np.cos(np.radians(10.0))
    assert np.allclose(lat.normal[left], [0.0, s, c])          # V: both halves rise outboard
    assert np.allclose(lat.normal[~left], [0.0, -s, c])
    assert np.allclose(lat.span_width, SPAN / 10 / c)


def test_control_surface_boxes_and_hinge_line():
    le = np.array([[0.0, 0.0, 0.0], [0.1, 2.0, 0.0]])
    pf = Planform(le, [0.4, 0.2], n_span=10, n_chord=6,
                  control_surfaces=(ControlSurface("elevon", 0.75, 1.0, 1.8),))
    assert np.isclose(pf.chordwise_fractions(), 0.75).any()
    lat = build_lattice(pf)
    assert lat.control_surface_names == ("elevon",)
    tagged = lat.control_surface == 0
    ymid = lat.collocation[:, 1]
    assert np.all((ymid[tagged] > 1.0) & (ymid[tagged] < 1.8))
    # boxes aft of the hinge only: their leading edges at 75 % of the local chord
    frac = (lat.corners[tagged, 0, 0] - (0.05 * lat.corners[tagged, 0, 1])) / (
        0.4 - 0.1 * lat.corners[tagged, 0, 1])
    assert np.all(frac > 0.75 - 1e-9)
    # 6 chordwise boxes shared 4 + 2 between the parts ahead of and behind the hinge;
    # strips with mid-span in [1.0, 1.8]: y = 1.1, 1.3, 1.5, 1.7
    assert np.unique(lat.strip[tagged]).size == 4 and tagged.sum() == 8


def test_port_wing_root_to_tip_is_reoriented_and_twist_is_nose_up():
    """Stations in any order (a port wing given root -> tip): normals up, positive twist nose
    up on both sides (normal tilted aft)."""
    tw = np.radians([3.0, 3.0])
    right = Planform(np.array([[0.0, 0.3, 0.0], [0.0, 2.4, 0.0]]), [0.3, 0.3], twist=tw,
                     twist_axis=0.3, n_span=4, n_chord=3)
    left = Planform(np.array([[0.0, -0.3, 0.0], [0.0, -2.4, 0.0]]), [0.3, 0.3], twist=tw,
                    twist_axis=0.3, n_span=4, n_chord=3)
    for pf in (right, left):
        lat = build_lattice(pf)
        assert np.all(lat.normal[:, 2] > 0.99)
        assert np.allclose(lat.normal[:, 0], np.sin(np.radians(3.0)))
        # twist about the 30 % chord point: leading edge up, trailing edge down
        sa = 0.3 * np.sin(np.radians(3.0))
        assert np.allclose(lat.corners[lat.chordwise == 0, 0, 2], 0.3 * sa)
        assert np.allclose(lat.corners[lat.chordwise == 2, 1, 2], -0.7 * sa)
    both = build_lattice([left, right])
    assert mirror_permutation(both) is not None


def test_mirror_permutation():
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 8, 2))
    perm = mirror_permutation(lat)
    assert perm is not None
    assert np.allclose(lat.collocation[perm] * [1, -1, 1], lat.collocation)
    asym = build_lattice(Planform(np.array([[0.0, -2.0, 0.0], [0.0, 2.5, 0.0]]), [0.3, 0.3],
                                  n_span=9, n_chord=2))
    assert mirror_permutation(asym) is None


def _rigid_nodes(nodes, rot, centre, shift):
    u = (rot.apply(nodes - centre) + centre + shift) - nodes
    return u, np.repeat(rot.as_matrix()[None], nodes.shape[0], axis=0)


def test_deform_lattice_identity_and_rigid_motion():
    le = np.array([[0.1, -2.4, 0.0], [0.0, 0.0, 0.0], [0.1, 2.4, 0.0]])
    pf = Planform(le, [0.2, 0.36, 0.2], twist=np.radians([-2.0, 0.0, -2.0]), twist_axis=0.3,
                  n_span=(6, 6), n_chord=4)
    lat0 = build_lattice(pf)
    nodes = np.c_[0.3 * np.array([0.2, 0.36, 0.2]) + le[:, 0], le[:, 1], le[:, 2]]
    fine = np.c_[np.interp(np.linspace(-2.4, 2.4, 25), nodes[:, 1], nodes[:, 0]),
                 np.linspace(-2.4, 2.4, 25), np.zeros(25)]
    same = deform_lattice(pf, fine, np.zeros((25, 3)), np.repeat(np.eye(3)[None], 25, 0))
    assert np.allclose(same.corners, lat0.corners, atol=1e-14)
    rot = Rotation.from_rotvec([0.1, -0.2, 0.05])
    centre, shift = np.array([0.2, 0.0, 0.1]), np.array([0.3, -0.1, 0.4])
    u, r = _rigid_nodes(fine, rot, centre, shift)
    moved = deform_lattice(pf, fine, u, r)
    expect = rot.apply(lat0.corners.reshape(-1, 3) - centre) + centre + shift
    assert np.allclose(moved.corners.reshape(-1, 3), expect, atol=1e-12)
    assert np.allclose(moved.area, lat0.area)


def test_deform_lattice_bending_and_twist():
    """Beam bent up (tip 20 % of the semispan) with a twist: sections follow rigidly; the
    projected span shrinks (foreshortening) and the boxes keep their size."""
    h = SPAN / 2
    pf = rectangular_wing(SPAN, C_REF, 20, 4)
    lat0 = build_lattice(pf)
    s = np.linspace(-h, h, 41)                       # arc length along the bent beam
    kappa = 2 * 0.2 / h                              # circular arc with tip rise ~0.2 h
    ang = kappa * s
    pos = np.c_[np.full(s.size, 0.25 * C_REF), np.sin(ang) / kappa,
                (1.0 - np.cos(ang)) / kappa]
    nodes = np.c_[np.full(s.size, 0.25 * C_REF), s, np.zeros(s.size)]
    twist = np.radians(3.0) * s / h
    rots = (Rotation.from_rotvec(np.c_[ang, np.zeros_like(s), np.zeros_like(s)])
            * Rotation.from_rotvec(np.c_[np.zeros_like(s), twist, np.zeros_like(s)])).as_matrix()
    lat = deform_lattice(pf, nodes, pos - nodes, rots)
    assert np.allclose(lat.area, lat0.area, rtol=3e-3)      # warped by the twist gradient
    assert lat.corners[:, :, 1].max() < h - 1e-3                # foreshortened
    tip = np.argmax(lat.collocation[:, 1])
    assert 0.15 * h < lat.collocation[tip, 2] < 0.25 * h
    assert lat.normal[tip, 1] < -0.3                           # tilted inboard at the tip
    assert lat.normal[tip, 0] > 0.0                            # nose-up twist at the right tip
