"""Doublet lattice side by side with DLR PanelAero on identical lattices.

Quantity compared: the downwash-to-pressure matrix Qjj (dcp = Qjj w, PanelAero's
``-inv(Ajj)``), at Mach 0 and 0.5 and PanelAero's reduced frequencies k = omega/U =
0, 0.05, 0.1, 0.2, 0.5, 1.0 [1/m]; flexwing is called with Nastran's k = omega c_ref / (2U)
= k_PanelAero * c_ref / 2.  PanelAero is run as its ``calc_Qjjs`` does (VLM steady part once
per Mach number, ``calc_Ajj`` per frequency), with ``method='quartic'`` (``calc_Qjjs`` of
PanelAero 2025.8 hard-wires 'parabolic').

Target: relative Frobenius difference <= 1e-3.  Observed: ~1e-15 (flat, curved) to ~1e-13
(dihedral).  Both codes implement the same equations (RTM 1998 quartic, Desmarais' kernel
integrals, VLM steady part, the same planar test |zbar| <= 0.001 e); the remaining
differences are round-off: flexwing integrates the quartic against the denominators by
Gauss-Legendre quadrature away from the sending box, where the closed forms that PanelAero
evaluates everywhere lose digits by cancellation (largest for the dihedral V, whose two halves
see each other far away and out of plane), and sums the kernel differently.
"""

import copy
import logging

import numpy as np
import pytest

from simulator.aero import dlm
from simulator.aero.lattice import panelaero_aerogrid
from simulator.aero.options import KernelMethod

from .lattices import C_REF

panelaero_dlm = pytest.importorskip("panelaero.DLM")
panelaero_vlm = pytest.importorskip("panelaero.VLM")

K_PANELAERO = [0.0, 0.05, 0.1, 0.2, 0.5, 1.0]


def _panelaero_qjj(grid, mach, ks, method: KernelMethod):
    """PanelAero's Qjj; its method names are the KernelMethod values."""
    logging.getLogger().setLevel(logging.ERROR)
    a0, _ = panelaero_vlm.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach)
    out = []
    for k in ks:
        a = a0 if k == 0.0 else a0 + panelaero_dlm.calc_Ajj(
            aerogrid=copy.deepcopy(grid), Ma=mach, k=k, method=method.value)
        out.append(-np.linalg.inv(a))
    return out


def _rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("mach", [0.0, 0.5])
@pytest.mark.parametrize("name", ["flat", "dihedral", "curved"])
def test_qjj_matches_panelaero_quartic(comparison_lattices, name, mach):
    lat = comparison_lattices[name]
    ref = _panelaero_qjj(panelaero_aerogrid(lat), mach, K_PANELAERO, KernelMethod.QUARTIC)
    ours = dlm.downwash_to_pressure_matrices(lat, mach, [k * C_REF / 2 for k in K_PANELAERO],
                                             C_REF)
    diffs = [_rel(a, b) for a, b in zip(ours, ref)]
    assert max(diffs) <= 1e-3, diffs
    # and, in fact, to round-off
    assert max(diffs) < 1e-10, diffs


def test_parabolic_option_matches_panelaero_parabolic(comparison_lattices):
    """The 1971 parabolic method with Laschka's integrals (kept for old results, e.g. Blair)."""
    lat = comparison_lattices["flat"]
    ks = [0.1, 1.0]
    ref = _panelaero_qjj(panelaero_aerogrid(lat), 0.5, ks, KernelMethod.PARABOLIC)
    ours = dlm.downwash_to_pressure_matrices(lat, 0.5, [k * C_REF / 2 for k in ks], C_REF,
                                             method=KernelMethod.PARABOLIC)
    assert max(_rel(a, b) for a, b in zip(ours, ref)) < 1e-10


def test_panelaero_sign_convention(comparison_lattices):
    """dcp = Qjj w with w the onset normal flow (angle of attack): w = 1 lifts the wing."""
    lat = comparison_lattices["flat"]
    q = dlm.downwash_to_pressure_matrices(lat, 0.0, [0.0], C_REF)[0]
    cl = np.sum(q @ np.ones(lat.n) * lat.area).real / lat.area.sum()
    assert 4.5 < cl < 6.0


def test_deformed_twisted_lattice_against_panelaero():
    """A lattice from :func:`deform_lattice` (beam bent up to a 15 % tip rise, 4 deg tip twist):
    the incremental (oscillatory) part equals PanelAero's quartic to round-off; the steady
    part differs only through the x component of the tilted normals, which flexwing's vortex
    lattice keeps (n_x u / beta) and PanelAero's drops (with n_x zeroed they agree)."""
    from scipy.spatial.transform import Rotation
    from simulator.aero import vlm
    from simulator.aero.planform import deform_lattice, rectangular_wing

    from .lattices import SPAN
    h = SPAN / 2
    pf = rectangular_wing(SPAN, C_REF, 24, 4)
    s = np.linspace(-h, h, 25)
    kappa = 2 * 0.15 / h
    ang = kappa * s
    nodes = np.c_[np.full(s.size, 0.3 * C_REF), s, np.zeros(s.size)]
    pos = np.c_[nodes[:, 0], np.sin(ang) / kappa, (1.0 - np.cos(ang)) / kappa]
    rot = (Rotation.from_rotvec(np.c_[ang, 0 * s, 0 * s])
           * Rotation.from_rotvec(np.c_[0 * s, np.radians(4.0) * np.abs(s) / h, 0 * s]))
    lat = deform_lattice(pf, nodes, pos - nodes, rot.as_matrix())
    grid = panelaero_aerogrid(lat)
    logging.getLogger().setLevel(logging.ERROR)
    mach, kpa = 0.5, 0.5
    prep = dlm.prepare_doublet_lattice(lat, mach, use_mirror=False)
    inc = dlm.normalwash_matrix(prep, kpa * C_REF / 2, C_REF) - prep.steady
    ref_inc = panelaero_dlm.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach, k=kpa,
                                     method=KernelMethod.QUARTIC.value)
    assert _rel(inc, ref_inc) < 1e-10
    ref0, _ = panelaero_vlm.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach)
    assert 1e-6 < _rel(prep.steady, ref0) < 1e-2

    class _Receivers:           # the same receiving points, normals with n_x removed
        collocation = lat.collocation
        normal = lat.normal * [0.0, 1.0, 1.0]
    d_yz = vlm.normalwash_matrix(lat, mach, receivers=_Receivers)
    assert _rel(d_yz, ref0) < 1e-12
