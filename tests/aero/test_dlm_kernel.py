"""Doublet-lattice internals: kernel integrals, quadrature weights, limits and symmetry paths."""

import numpy as np
import pytest
from scipy.integrate import quad

from simulator.aero import dlm, dlm_kernel, dlm_weights, vlm
from simulator.aero.lattice import mirror_lattice
from simulator.aero.options import KernelApproximation, SteadyPart, Symmetry
from simulator.aero.planform import build_lattice, rectangular_wing

from .lattices import C_REF, SPAN


def _exact_integral(u1, kappa, power):
    """int_{u1}^inf e^{-i kappa t} (1 + t^2)^(-power) dt by adaptive quadrature."""
    f = lambda t, part: (np.cos(kappa * t) if part == 0 else -np.sin(kappa * t)) / (
        1.0 + t * t) ** power
    upper = 400.0
    re = quad(f, u1, upper, args=(0,), limit=400)[0]
    im = quad(f, u1, upper, args=(1,), limit=400)[0]
    return re + 1j * im


@pytest.mark.parametrize("approximation,tol", [(KernelApproximation.DESMARAIS, 3e-4),
                                                (KernelApproximation.LASCHKA, 8e-3)])
def test_kernel_integrals_against_quadrature(approximation, tol):
    """I1, I2 of Landahl's kernel (any sign of u1) from the exponential approximations.

    Tolerance: the approximation error of the exponential fits of 1 - u/sqrt(1+u^2), amplified
    in I2 by the kappa^2 term and for u1 < 0 by the reflection (observed max 2.1e-4 for
    Desmarais' 12 terms, 5.3e-3 for Laschka's 11)."""
    for u1 in (-3.0, -0.7, 0.0, 0.4, 2.5):
        for kappa in (0.0, 0.3, 1.5, 4.0):
            i1, i2 = dlm_kernel.kernel_integrals(np.array([u1]), np.array([kappa]), approximation)
            assert abs(i1[0] - _exact_integral(u1, kappa, 1.5)) < tol
            assert abs(i2[0] - _exact_integral(u1, kappa, 2.5)) < tol


def test_kernel_functions_reduce_to_steady_at_zero_frequency():
    x0 = np.array([-0.5, -0.1, 0.05, 0.3, 2.0])
    r1 = np.array([0.2, 0.5, 0.1, 1.0, 0.3])
    for mach in (0.0, 0.5):
        k1, k2, k10, k20 = dlm_kernel.kernel_functions(x0, r1, 0.0, mach)
        assert np.allclose(k1, k10, atol=2e-5)
        assert np.allclose(k2, k20, atol=2e-5)


def test_line_integrals_against_quadrature():
    """Closed-form moment integrals of the doublet line (non-planar near field)."""
    e = 0.3
    for y, z in ((0.1, 0.05), (0.31, 0.02), (0.6, 0.2), (-0.45, 0.4), (0.0, 0.5)):
        I, J = dlm_weights.line_integrals(np.array([y]), np.array([z]), np.array([e]),
                                          np.array([False]))
        for n in range(5):
            qi = quad(lambda t: t ** n / ((y - t) ** 2 + z * z), -e, e, points=[y], limit=200)[0]
            qj = quad(lambda t: t ** n / ((y - t) ** 2 + z * z) ** 2, -e, e, points=[y],
                      limit=200)[0]
            assert abs(I[0, n] - qi) <= 1e-9 * max(1.0, abs(qi))
            assert abs(J[0, n] - qj) <= 1e-8 * max(1.0, abs(qj))


def test_weights_continuous_between_closed_form_and_gauss():
    """Near field (closed form) and far field (Gauss) weights agree across the switch."""
    e = np.array([0.1, 0.1])
    z = np.array([0.02, 0.02])
    y = np.array([0.1 + 2.0 * 0.1 * 0.999, 0.1 + 2.0 * 0.1 * 1.001])   # pole at 2e, both sides
    for planar in (False, True):
        zz = z if not planar else np.zeros(2)
        g1, g2 = dlm_weights.kernel_weights(y, zz, e, np.array([planar, planar]))
        assert np.allclose(g1[0], g1[1], rtol=2e-2)
        # exact identity for the weights: they integrate the polynomial 1 exactly
        for yi, zi, gi in zip(y, zz, g1):
            ref = quad(lambda t: 1.0 / ((yi - t) ** 2 + zi ** 2), -0.1, 0.1)[0]
            assert abs(gi.sum() - ref) < 1e-10 * ref


def test_incremental_part_vanishes_as_k_goes_to_zero(comparison_lattices):
    lat = comparison_lattices["dihedral"]
    prep = dlm.prepare_doublet_lattice(lat, 0.5, use_mirror=False)
    d0 = vlm.normalwash_matrix(lat, 0.5)
    for k, tol in ((1e-4, 1e-3), (1e-6, 1e-5)):
        d = dlm.normalwash_matrix(prep, k, C_REF)
        assert np.linalg.norm(d - d0) / np.linalg.norm(d0) < tol


def test_mirror_speedup_equals_full_evaluation(comparison_lattices):
    """Mirror-symmetric lattices: half the rows evaluated, identical result."""
    for name in ("flat", "dihedral", "curved"):
        lat = comparison_lattices[name]
        full = dlm.prepare_doublet_lattice(lat, 0.5, use_mirror=False)
        half = dlm.prepare_doublet_lattice(lat, 0.5, use_mirror=True)
        assert half.mirror is not None and half.rows.size == lat.n // 2
        k = 0.07
        assert np.allclose(dlm.normalwash_matrix(half, k, C_REF),
                           dlm.normalwash_matrix(full, k, C_REF), rtol=0, atol=1e-14)
        qa = dlm.downwash_to_pressure(half, k, C_REF)
        qb = dlm.downwash_to_pressure(full, k, C_REF)
        assert np.linalg.norm(qa - qb) / np.linalg.norm(qb) < 1e-12


@pytest.mark.parametrize("symmetry", [Symmetry.SYMMETRIC, Symmetry.ANTISYMMETRIC])
def test_half_lattice_with_image_equals_full_span(symmetry):
    """Half model + image for (anti)symmetric motion = full span with mirrored downwash."""
    dih = np.radians(5.0)
    half = build_lattice(rectangular_wing(SPAN / 2, C_REF, 8, 3, full_span=False,
                                          dihedral=dih))
    img = mirror_lattice(half)
    from simulator.aero.lattice import merge_lattices
    full = merge_lattices([img, half])
    k, mach = 0.12, 0.3
    qh = dlm.downwash_to_pressure_matrices(half, mach, [k], C_REF, symmetry=symmetry)[0]
    qf = dlm.downwash_to_pressure_matrices(full, mach, [k], C_REF)[0]
    rng = np.random.default_rng(1)
    w = rng.normal(size=half.n) + 1j * rng.normal(size=half.n)
    s = 1.0 if symmetry is Symmetry.SYMMETRIC else -1.0
    dcp_full = qf @ np.concatenate([s * w, w])
    assert np.allclose(qh @ w, dcp_full[half.n:], atol=1e-10)
    assert np.allclose(s * (qh @ w), dcp_full[:half.n], atol=1e-10)


def test_steady_kernel_option_close_to_vlm_away_from_the_box():
    """SteadyPart.KERNEL (Albano-Rodden 1969) differs from the VLM only by the spanwise fit of
    the steady kernel: close for well-separated boxes."""
    lat = build_lattice(rectangular_wing(SPAN, C_REF, 20, 2))
    d_k = dlm.prepare_doublet_lattice(lat, 0.0, steady=SteadyPart.KERNEL, use_mirror=False).steady
    d_v = vlm.normalwash_matrix(lat, 0.0)
    far = np.abs(lat.collocation[:, None, 1] - lat.doublet[None, :, 1]) > 4 * lat.span_width[0]
    assert np.allclose(d_k[far], d_v[far], rtol=1e-3, atol=1e-6)
