"""Doublet lattice against published numbers (/work/shared/reference/benchmarks.md).

Sign conventions.  flexwing (and Nastran / PanelAero): ``dcp = Qjj w`` with ``w`` the onset
normal flow relative to the box (the local angle of attack), ``dcp`` positive when the box
force points along +normal (up), time dependence e^{+i omega t}, and the reduced frequency
``k = omega c_ref / (2U)``.
"""

import copy
import logging

import numpy as np
import pytest

from simulator.aero import dlm
from simulator.aero.lattice import panelaero_aerogrid
from simulator.aero.options import KernelMethod, SteadyPart, Symmetry
from simulator.aero.planform import build_lattice, rectangular_wing

# --------------------------------------------------------------------------------------------
# Blair (WL-TR-92-3028) hand calculation
# --------------------------------------------------------------------------------------------
# Cp by chordwise row (LE first) and spanwise column (root first), w = -i on every box
BLAIR = np.array([
    [-0.549 + 6.268j, -0.591 + 5.809j, -0.583 + 4.547j],
    [-3.886 + 2.450j, -3.641 + 2.153j, -2.898 + 1.466j],
    [-3.874 + 1.175j, -3.623 + 1.028j, -2.889 + 0.712j],
])
SEMISPAN = CHORD = 12.0


def _blair_lattice(full_span: bool = False):
    if full_span:
        return build_lattice(rectangular_wing(2 * SEMISPAN, CHORD, 6, 3))
    return build_lattice(rectangular_wing(SEMISPAN, CHORD, 3, 3, full_span=False))


def _table(cp_boxes: np.ndarray, full_span: bool) -> np.ndarray:
    """Box Cp of the lattice (spanwise-major) -> Blair's 3 x 3 table (rows chordwise)."""
    return (cp_boxes.reshape(6, 3)[3:] if full_span else cp_boxes.reshape(3, 3)).T


def _blair_cp(method: KernelMethod, steady: SteadyPart, full_span: bool = False) -> np.ndarray:
    """Cp table (3 x 3) of Blair's case: square 12 x 12 semispan, 3 x 3 boxes, Mach 0.5,
    k = 1 on the semichord 6 (c_ref = 12 with k = omega c_ref / 2U), symmetric.

    Blair's downwash is the normalwash induced by the doublet sheet, ``w_Blair = D dcp``, the
    opposite sign of flexwing's onset-flow downwash: Blair's w = -i is flexwing's w = +i."""
    lat = _blair_lattice(full_span)
    symmetry = None if full_span else Symmetry.SYMMETRIC
    q = dlm.downwash_to_pressure_matrices(lat, 0.5, [1.0], CHORD, symmetry=symmetry,
                                          method=method, steady=steady)[0]
    return _table(q @ np.full(lat.n, 1j), full_span)


def _panelaero_blair_cp(method: KernelMethod) -> np.ndarray:
    """PanelAero's Cp table of Blair's case on the full-span lattice, as its ``calc_Qjjs``
    builds Qjj (steady part from its VLM); its k is omega/U = 1 / semichord = 1/6."""
    panelaero_dlm = pytest.importorskip("panelaero.DLM")
    panelaero_vlm = pytest.importorskip("panelaero.VLM")
    logging.getLogger().setLevel(logging.ERROR)
    grid = panelaero_aerogrid(_blair_lattice(full_span=True))
    a = (panelaero_vlm.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5)[0]
         + panelaero_dlm.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=0.5, k=2.0 / CHORD,
                                  method=method.value))
    return _table(-np.linalg.inv(a) @ np.full(grid["n"], 1j), full_span=True)


def test_blair_hand_calculation_reproduced_with_its_method():
    """Blair's table is the Albano-Rodden (1969) scheme: the *whole* kernel, steady part
    included, interpolated parabolically across each box, with the 1971 parabolic fit (here
    with Laschka's integral approximation).  Reproduced to the rounding of the published
    three-decimal table plus hand round-off: tolerance 2e-3 absolute."""
    cp = _blair_cp(KernelMethod.PARABOLIC, SteadyPart.KERNEL)
    assert np.max(np.abs(cp - BLAIR)) < 2e-3


def test_blair_full_span_equals_half_span_with_image():
    cp_half = _blair_cp(KernelMethod.PARABOLIC, SteadyPart.KERNEL)
    cp_full = _blair_cp(KernelMethod.PARABOLIC, SteadyPart.KERNEL, full_span=True)
    assert np.max(np.abs(cp_full - cp_half)) < 1e-10


def test_blair_case_with_the_peer_codes_parabolic_method_is_panelaeros():
    """PanelAero's 'parabolic' method is the 1971 parabola with the steady part from the
    horseshoe vortex lattice (as Nastran), not from the parabolic steady kernel as in Blair's
    hand calculation.  flexwing with that variant (PARABOLIC, SteadyPart.VLM) gives PanelAero's
    table to round-off (1e-10 absolute: the same equations, summed in another order), and so
    benchmarks.md's "a published peer DLM code reproduces this table only to about 0.3
    absolute": stated to one significant figure, i.e. 0.25-0.35.  That difference is the
    steady part alone: with the steady kernel (previous test) the parabola gives Blair's table."""
    ours = _blair_cp(KernelMethod.PARABOLIC, SteadyPart.VLM)
    peer = _panelaero_blair_cp(KernelMethod.PARABOLIC)
    assert np.max(np.abs(ours - peer)) < 1e-10
    assert 0.25 <= np.max(np.abs(peer - BLAIR)) <= 0.35


def test_blair_case_with_the_default_method_is_panelaeros_quartic():
    """flexwing's default (RTM 1998 quartic, steady part from the VLM, as Nastran) against
    PanelAero's 'quartic' on Blair's lattice: round-off, 1e-10 absolute.

    Documented difference, not a tolerance: on this lattice the default differs from Blair's
    table by more than the peer's 0.3 (about 0.5, in the leading-edge row), because both of its
    ingredients depart from Blair's method and the lattice is extremely coarse (k x box chord
    = 2/3 rad, box span 4 = 2/3 of the semichord): the exact steady horseshoe instead of the
    steady parabola moves Cp by up to 0.30 (previous test), and the quartic instead of the
    parabola across each box by up to 0.5 with either steady part.  The sign pattern (large
    positive imaginary part at the leading edge, negative real parts behind it) is Blair's."""
    ours = _blair_cp(KernelMethod.QUARTIC, SteadyPart.VLM)
    assert np.max(np.abs(ours - _panelaero_blair_cp(KernelMethod.QUARTIC))) < 1e-10
    assert np.all(np.sign(ours.real) == np.sign(BLAIR.real))
    assert np.all(np.sign(ours.imag) == np.sign(BLAIR.imag))


# --------------------------------------------------------------------------------------------
# van Zyl: rectangular wing, aspect ratio 20, pitching about mid-chord
# --------------------------------------------------------------------------------------------
# CL_alpha read off a plot (about +-0.2) at "k based on chord"
VAN_ZYL = {0.0: 5.5, 0.5: 4.3 + 0.2j, 1.0: 3.8 + 1.5j, 2.0: 3.4 + 4.0j, 4.0: 2.9 + 8.2j}


def test_van_zyl_pitching_wing():
    """AR 20 rectangular wing, 10 chordwise x 40 spanwise boxes on the semispan (with the image
    half), Mach 0, pitching about mid-chord; CL per radian of pitch.

    "k based on chord" is k_c = omega c / U, so flexwing's (Nastran's, semichord) k = k_c / 2.
    That reading is the consistent one: at k_c = 2 the table's 3.4 + 4.0i is close to 2-D
    Theodorsen at the semichord k = 1 (3.7 + 4.2i, less 3-D relief), whereas taking the table's
    k on the semichord gives 1.7 + 13.3i at k = 4 (table 2.9 + 8.2i).  Tolerance: +-0.2 on real
    and imaginary parts (the plot reading); observed max deviation 0.12.
    """
    c = 1.0
    lat = build_lattice(rectangular_wing(10.0 * c, c, 40, 10, full_span=False))
    kc = np.array(list(VAN_ZYL))
    qs = dlm.downwash_to_pressure_matrices(lat, 0.0, kc / 2.0, c, symmetry=Symmetry.SYMMETRIC)
    x = lat.collocation[:, 0]
    for k_c, q in zip(kc, qs):
        k = k_c / 2.0
        # pitch theta about x = c/2, nose up: u_z = -theta (x - c/2); w = -(du_z/dx + i k' u_z)
        w = 1.0 + 1j * (2.0 * k / c) * (x - 0.5 * c)
        cl = np.sum((q @ w) * lat.area) / lat.area.sum()
        ref = VAN_ZYL[k_c]
        assert abs(cl.real - ref.real) <= 0.2, (k_c, cl, ref)
        assert abs(cl.imag - np.imag(ref)) <= 0.2, (k_c, cl, ref)
