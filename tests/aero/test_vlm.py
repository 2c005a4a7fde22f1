"""Steady vortex lattice: PanelAero side by side, lift-curve slopes, loads, symmetry.

Lift-curve slopes and Helmbold.  Helmbold's formula CLa = 2 pi A / (2 + sqrt(A^2 + 4)) was
derived for the *elliptic* wing (Helmbold 1942, "Der unverwundene Ellipsenflügel als tragende
Wirbelfläche").  The vortex lattice reproduces it within 3 % on elliptic planforms of aspect
ratio 8 and 17 (-1.9 %, -0.7 % with 48 x 4 boxes on the semispan) and within 4 % at A = 4
(-3.2 %).  On *rectangular* wings the converged lattice (Richardson-extrapolated) lies 7.0 %,
6.5 % and 4.8 % below Helmbold at A = 4, 8, 17: the rectangular loading is less efficient than
the elliptic one (Glauert's tau) and the formula does not know the planform, so the brief's
"within 3 % of Helmbold" cannot hold for rectangular wings.  The rectangular slopes are
checked instead against Prandtl's lifting line for the same rectangular planform (Glauert's
series, computed here): the lifting-surface deficit falls with aspect ratio (-10.4 %, -5.2 %,
-2.4 % at A = 4, 8, 17) as it must, and the lattice converges (first order in the spanwise box
width, the usual rate with the tip trailing vortex on the tip edge).

Rectangular-wing reference: Tuck's accurate solutions of the lifting-surface integral equation
for the flat rectangular wing, fitted by CLa = 2 pi - (pi/A)(ln A + 2.5620)
+ (1.404/A^2)(ln A + 3.645) (E. O. Tuck, "Some accurate solutions of the lifting surface
integral equation", J. Austral. Math. Soc. Ser. B 35 (1993) 127-144; the formula as quoted in
E. Branlard's welib, ``welib/airfoils/wings.py``, model "tuck").  It gives 3.624, 4.586, 5.318
at A = 4, 8, 17, themselves 6.7 %, 6.5 % and 4.8 % below Helmbold: the exact lifting-surface
slope of a rectangular wing is not within 3 % of Helmbold at any of these aspect ratios (the
gap, about (ln A - 1.44) / (2A) for large A, falls to 3 % only near A = 40).  The converged
lattice agrees with Tuck to -0.39 %, -0.03 %, -0.01 %.
"""

import copy

import numpy as np
import pytest

from simulator.aero import vlm
from simulator.aero.options import LoadMethod, Symmetry
from simulator.aero.planform import Planform, build_lattice, rectangular_wing

from .lattices import C_REF, SPAN


def helmbold(a):
    return 2.0 * np.pi * a / (2.0 + np.sqrt(a * a + 4.0))


def rectangular_lifting_line(a, n=120):
    """Prandtl's lifting line, rectangular wing, 2 pi sections (Glauert's series)."""
    th = np.linspace(0.0, 0.5 * np.pi, n + 1)[1:]
    odd = np.arange(1, 2 * n, 2)
    mu = 2.0 * np.pi / (4.0 * a)                      # c a0 / (4 b), chord 1, span a
    m = np.sin(np.outer(th, odd)) * (mu * odd[None, :] + np.sin(th)[:, None])
    coef = np.linalg.solve(m, mu * np.sin(th))
    return np.pi * a * coef[0]


def rect_slope(a, n_semispan, n_chord):
    lat = build_lattice(rectangular_wing(a / 2.0, 1.0, n_semispan, n_chord, full_span=False))
    return vlm.lift_slope(lat, 0.0, Symmetry.SYMMETRIC)


def elliptic_planform(a, n_semispan, n_chord):
    """Elliptic wing, straight quarter-chord line, stations clustered towards the tip."""
    c0 = 1.0
    h = 0.5 * a * np.pi * c0 / 4.0
    y = h * np.sin(np.linspace(0.0, 0.5 * np.pi, n_semispan + 1))
    c = c0 * np.sqrt(np.maximum(1.0 - (y / h) ** 2, 0.0))
    c[-1] = 1e-6 * c0
    le = np.c_[0.25 * (c0 - c), y, np.zeros_like(y)]
    return Planform(le, c, n_span=1, n_chord=n_chord)


def test_normalwash_matches_panelaero(comparison_lattices):
    pa_vlm = pytest.importorskip("panelaero.VLM")
    from simulator.aero.lattice import panelaero_aerogrid
    for lat in comparison_lattices.values():
        for mach in (0.0, 0.5):
            ref, _ = pa_vlm.calc_Ajj(copy.deepcopy(panelaero_aerogrid(lat)), mach)
            ours = vlm.normalwash_matrix(lat, mach)
            assert np.linalg.norm(ours - ref) / np.linalg.norm(ref) < 1e-12


@pytest.mark.parametrize("aspect", [4.0, 8.0, 17.0])
def test_rectangular_lift_slope_converges(aspect):
    """Spanwise refinement: monotone, first order (successive changes halve); chordwise
    refinement changes the slope by < 0.3 %."""
    base = int(8 * max(1.0, aspect / 8.0))
    vals = [rect_slope(aspect, base * f, 4) for f in (2, 4, 8)]
    d1, d2 = vals[1] - vals[0], vals[2] - vals[1]
    assert d1 < 0 and d2 < 0
    assert 0.35 < d2 / d1 < 0.65
    limit = vals[2] + d2 * (d2 / d1) / (1.0 - d2 / d1)      # Richardson
    assert abs(vals[2] / limit - 1.0) < 0.01
    assert abs(rect_slope(aspect, 2 * base, 8) / vals[0] - 1.0) < 3e-3


@pytest.mark.parametrize("aspect,tol", [(4.0, 0.04), (8.0, 0.03), (17.0, 0.03)])
def test_elliptic_lift_slope_vs_helmbold(aspect, tol):
    """Helmbold's formula on its own planform: within 3 % (A = 8, 17), 4 % (A = 4: the
    formula's own accuracy at low aspect ratio)."""
    lat = build_lattice(elliptic_planform(aspect, 48, 4))
    cla = vlm.lift_slope(lat, 0.0, Symmetry.SYMMETRIC)
    assert abs(cla / helmbold(aspect) - 1.0) < tol


def test_rectangular_lift_slope_vs_helmbold_and_lifting_line():
    """Rectangular wings: below Helmbold (elliptic) by less than 8 %; against the rectangular
    lifting line the deficit is the lifting-surface effect: within 3 % at A = 17 and shrinking
    with A."""
    deficit = []
    for a in (4.0, 8.0, 17.0):
        base = int(8 * max(1.0, a / 8.0))
        vals = [rect_slope(a, base * f, 4) for f in (2, 4)]
        extrapolated = 2.0 * vals[1] - vals[0]                   # first-order Richardson
        assert -0.08 < extrapolated / helmbold(a) - 1.0 < 0.0
        deficit.append(1.0 - extrapolated / rectangular_lifting_line(a))
    assert deficit[0] > deficit[1] > deficit[2] > 0.0
    assert deficit[2] < 0.03


def tuck_rectangular(a):
    """Tuck's (1993) fit of his accurate rectangular-wing lifting-surface lift slopes."""
    return (2.0 * np.pi - np.pi / a * (np.log(a) + 2.5620)
            + 1.404 / a ** 2 * (np.log(a) + 3.645))


@pytest.mark.parametrize("aspect,tol", [(4.0, 0.01), (8.0, 0.003), (17.0, 0.003)])
def test_rectangular_lift_slope_vs_tuck_lifting_surface(aspect, tol):
    """Converged lattice (first-order Richardson of 4 and 8 x base spanwise boxes, 4 chordwise;
    chordwise refinement adds < 0.1 %) against Tuck's lifting-surface fit (module docstring).
    Tolerance 1 % at A = 4, where the 1/A expansion of the fit is least accurate (it is not a
    low-aspect-ratio formula: at A = 1 it gives 3.35, twice the slender-wing pi A / 2), 0.3 % at
    A = 8, 17; observed -0.39 %, -0.03 %, -0.01 %.  Reported, not asserted here: the same
    slopes are 7.05 %, 6.54 %, 4.84 % below Helmbold (Tuck's: 6.68 %, 6.52 %, 4.83 %)."""
    base = int(8 * max(1.0, aspect / 8.0))
    vals = [rect_slope(aspect, base * f, 4) for f in (4, 8)]
    extrapolated = 2.0 * vals[1] - vals[0]
    assert abs(extrapolated / tuck_rectangular(aspect) - 1.0) < tol
    # the reference itself lies well outside 3 % of Helmbold
    assert tuck_rectangular(aspect) / helmbold(aspect) - 1.0 < -0.04


def test_prandtl_glauert_high_aspect_ratio():
    """Mach scaling: at high aspect ratio CLa(M) / CLa(0) tends to 1/beta."""
    lat = build_lattice(rectangular_wing(20.0, 1.0, 40, 4, full_span=False))
    r = vlm.lift_slope(lat, 0.6, Symmetry.SYMMETRIC) / vlm.lift_slope(lat, 0.0, Symmetry.SYMMETRIC)
    assert 1.15 < r < 1.25          # 1/beta = 1.25; 3-D relief reduces it at A = 40


def test_symmetry_plane_equals_full_span():
    half = build_lattice(rectangular_wing(SPAN / 2, C_REF, 12, 3, full_span=False))
    full = build_lattice(rectangular_wing(SPAN, C_REF, 24, 3))
    assert abs(vlm.lift_slope(half, 0.3, Symmetry.SYMMETRIC) - vlm.lift_slope(full, 0.3)) < 1e-10


def test_steady_loads_pressure_and_kutta_joukowski():
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 20, 4))
    alpha = np.radians(3.0)
    w = vlm.freestream_downwash(lat, alpha)
    assert np.allclose(w, np.sin(alpha))
    q = 250.0
    p = vlm.steady_loads(lat, w, dynamic_pressure=q, c_ref=C_REF, alpha=alpha,
                         moment_reference=(0.25 * C_REF, 0.0, 0.0))
    kj = vlm.steady_loads(lat, w, dynamic_pressure=q, c_ref=C_REF, alpha=alpha,
                          method=LoadMethod.KUTTA_JOUKOWSKI, moment_reference=(0.25 * C_REF, 0, 0))
    assert np.allclose(p.forces, kj.forces)             # flat boxes: the same normal force
    cla = vlm.lift_slope(lat)
    assert abs(p.cl - cla * np.sin(alpha) * np.cos(alpha)) < 1e-12
    # rectangular unswept wing: centre of pressure near the quarter chord
    assert abs(p.cm) < 0.01 * p.cl
    assert abs(p.force[1]) < 1e-9 * abs(p.force[2])


def test_deformed_lattice_loads_use_deformed_normals():
    """A twisted (deformed) wing: the normals carry the incidence; the pressure method gives
    a force along the tilted normal (nose up: tilted aft, +x), Kutta-Joukowski one normal to
    the free stream."""
    le = np.array([[0.0, -SPAN / 2, 0.0], [0.0, 0.0, 0.0], [0.0, SPAN / 2, 0.0]])
    pf = Planform(le, np.full(3, C_REF), twist=np.radians([2.0, 2.0, 2.0]), twist_axis=0.25,
                  n_span=(10, 10), n_chord=4)
    lat = build_lattice(pf)
    w = vlm.freestream_downwash(lat, 0.0)
    assert np.allclose(w, np.sin(np.radians(2.0)))
    p = vlm.steady_loads(lat, w)
    kj = vlm.steady_loads(lat, w, method=LoadMethod.KUTTA_JOUKOWSKI)
    assert p.force[0] > 0.0 and abs(kj.force[0]) < 1e-12
    assert abs(p.force[0] / p.force[2] - np.tan(np.radians(2.0))) < 1e-9
    assert abs(p.force[2] - kj.force[2]) < 2e-3 * kj.force[2]


def test_blocked_normalwash_equals_the_full_vector_reference(comparison_lattices):
    """The blocked normal-component build of D equals n' . horseshoe_velocity (the full
    Biot-Savart vectors) to round-off, also for receivers on vortex lines (no contribution
    from that line) and with the Prandtl-Glauert stretching.  Tolerance 1e-12 of max |D|
    (observed 5e-16 on these lattices; 2e-13 on the flying wing's 768-box lattice, whose
    kinked leading edge puts doublet points nearly in line with neighbouring bound vortices,
    where large trailing-leg terms cancel)."""
    for lat in comparison_lattices.values():
        on_lines = np.vstack([lat.collocation, lat.doublet, lat.doublet_left,
                              lat.doublet_right + [0.3, 0.0, 0.0]])
        normals = np.vstack([lat.normal] * 4)
        for mach in (0.0, 0.5):
            args = (on_lines, normals, lat.doublet_left, lat.doublet_right, lat.chord, mach)
            ref = vlm._normalwash_reference(*args)
            fast = vlm._normalwash_block(*args)
            assert np.all(np.isfinite(fast))
            assert np.max(np.abs(fast - ref)) <= 1e-12 * np.max(np.abs(ref))
            colloc = slice(0, lat.n)
            assert np.max(np.abs(fast[colloc] - ref[colloc])) <= 1e-14 * np.max(np.abs(ref))


def test_steady_pressure_mirror_halves_equal_the_full_solve():
    """A symmetric deformed lattice (bent up, twisted, swept) solved as symmetric and
    antisymmetric halves gives the full LU solution and -inv(D) w, for any downwash
    (sideslip: antisymmetric part); an asymmetric lattice takes the full solve.  Tolerance
    1e-12 relative (observed 5e-16)."""
    from scipy.spatial.transform import Rotation
    from simulator.aero.lattice import mirror_halves
    from simulator.aero.planform import deform_lattice

    h = SPAN / 2
    le = np.array([[0.2, -h, 0.0], [0.0, 0.0, 0.0], [0.2, h, 0.0]])
    pf = Planform(le, [0.2, 0.36, 0.2], twist=np.radians([-2.0, 0.0, -2.0]), twist_axis=0.3,
                  n_span=(12, 12), n_chord=4)
    s = np.linspace(-h, h, 25)
    nodes = np.c_[0.3 * np.interp(np.abs(s), [0, h], [0.36, 0.2]) + 0.2 * np.abs(s) / h, s,
                  np.zeros_like(s)]
    u = np.c_[np.zeros_like(s), np.zeros_like(s), 0.1 * (s / h) ** 2]
    rot = Rotation.from_rotvec(np.c_[0.2 * s / h, -0.05 * np.abs(s) / h, 0 * s]).as_matrix()
    lat = deform_lattice(pf, nodes, u, rot)
    assert mirror_halves(lat, 1e-12) is not None
    w = vlm.freestream_downwash(lat, np.radians(4.0), np.radians(3.0))
    d = vlm.normalwash_matrix(lat, 0.4)
    ref = -np.linalg.inv(d) @ w
    for mirror in (True, False):
        dcp = vlm.steady_pressure(lat, w, 0.4, use_mirror=mirror)
        assert np.linalg.norm(dcp - ref) <= 1e-12 * np.linalg.norm(ref)
    u_asym = u * (1.0 + 0.2 * (s > 0))[:, None]
    lat2 = deform_lattice(pf, nodes, u_asym, rot)
    assert mirror_halves(lat2, 1e-12) is None
    w2 = vlm.freestream_downwash(lat2, np.radians(4.0))
    ref2 = -np.linalg.inv(vlm.normalwash_matrix(lat2, 0.4)) @ w2
    assert np.linalg.norm(vlm.steady_pressure(lat2, w2, 0.4) - ref2) <= 1e-12 * np.linalg.norm(ref2)
