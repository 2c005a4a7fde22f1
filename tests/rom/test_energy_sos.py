"""The second-order strain form of the strain energy (simulator.rom.energy_sos).

References: the sum of squares 1/2 (q + C m2)^T E1 (q + C m2) + 1/2 |R m2|^2 evaluated directly
(its expansion into the energy polynomial must equal it, and it is >= 0 by construction), finite
differences of that energy (the force is its gradient), and, for the fit, the energy the
synthetic samples were made from.
"""

import numpy as np
import pytest

from simulator.rom.energy import (
    energy_monomial_mask,
    fit_strain_energy,
    force_coefficients,
    strain_energy_value,
)
from simulator.rom.energy_sos import (
    fit_strain2,
    fit_strain2_factors,
    schur_stiffness,
    strain2_energy,
    strain2_value,
)
from simulator.rom.polynomial import ModalPolynomial

N_COORDS, COORDS = 5, [0, 1, 2, 3]  # coordinate 4: residual flexibility, linear only


def _strain2(seed, rank=3, scale=1.0):
    """(E1 (5, 5) positive definite and coupled to the linear coordinate, C (4, 10), R (rank, 10))."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(N_COORDS, N_COORDS))
    E1 = A @ A.T + N_COORDS * np.eye(N_COORDS)
    C = scale * rng.normal(size=(len(COORDS), 10))
    R = scale * rng.normal(size=(rank, 10))
    return E1, C, R


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_expansion_is_the_sum_of_squares_and_bounded_below(seed):
    """The expanded polynomial equals the sum of squares on random states (to rounding), is >= 0
    on large random draws although its cubic part alone takes either sign, has no monomial of
    the linear coordinate, and its force is the sum of squares' gradient (central differences,
    h = 1e-6: error O(h^2))."""
    E1, C, R = _strain2(seed)
    a = strain2_energy(schur_stiffness(E1, COORDS), C, R, N_COORDS, COORDS)
    assert not np.any(a[~energy_monomial_mask(N_COORDS, [], [4])])
    rng = np.random.default_rng(10 + seed)
    q = 3.0 * rng.normal(size=(500, N_COORDS))
    direct = strain2_value(E1, C, R, COORDS, q)
    np.testing.assert_allclose(strain_energy_value(E1, a, q), direct, rtol=1e-11, atol=0)
    assert direct.min() >= 0.0
    poly = ModalPolynomial(E1, *force_coefficients(a, N_COORDS))
    qk, h = q[0] / 3.0, 1e-6
    def u(x):
        return strain2_value(E1, C, R, COORDS, x)

    grad = np.array([(u(qk + h * e) - u(qk - h * e)) / (2 * h) for e in np.eye(N_COORDS)])
    np.testing.assert_allclose(poly.force(qk), grad, rtol=0, atol=1e-7 * np.abs(grad).max())
    # the nonlinear force is nonzero in the bending equations only
    assert not np.any(poly.E2[4]) and not np.any(poly.E3[4])


def test_a_zero_rank_form_softens_and_stays_bounded():
    """One coordinate, U = 1/2 k (q + c q^2)^2: the tangent k (1 + 6 c q + 6 c^2 q^2) softens,
    through zero, to -k / 2 at q = -1 / (2 c) (the strain's turning point), and U >= 0 where the
    cubic energy 1/2 k q^2 + k c q^3 alone is unbounded."""
    k, c = 2.0, 0.5
    E1, C, R = np.array([[k]]), np.array([[c]]), np.zeros((0, 1))
    a = strain2_energy(E1, C, R, 1, [0])
    poly = ModalPolynomial(E1, *force_coefficients(a, 1))
    q = -1.0 / (2 * c)
    assert poly.tangent(np.array([q]))[0, 0] == pytest.approx(-k / 2)
    qs = np.linspace(-10, 10, 201)[:, None]
    assert strain2_value(E1, C, R, [0], qs).min() >= 0.0
    assert strain_energy_value(E1, a * np.array([1.0, 0.0]), qs).min() < 0.0  # its cubic part alone


def test_fit_recovers_the_energy_the_samples_were_made_from():
    """Samples of the gradient of a known strain-2 energy (rank-3 R): the fit, without ridge,
    returns that energy polynomial (C and R themselves are not unique: R up to a rotation, and
    several C give one cubic)."""
    E1, C, R = _strain2(5, scale=0.3)
    a = strain2_energy(schur_stiffness(E1, COORDS), C, R, N_COORDS, COORDS)
    poly = ModalPolynomial(E1, *force_coefficients(a, N_COORDS))
    Q = np.random.default_rng(6).normal(size=(400, N_COORDS)) * np.array([1.0, 0.6, 0.4, 0.3, 0.1])
    mask = energy_monomial_mask(N_COORDS, [], [4])
    fit = fit_strain2_factors(Q, poly.nonlinear_force(Q), E1, include=mask, equations=COORDS,
                              tikhonov=0.0, max_iter=100, tol=1e-14)
    assert fit.fit.relative_residual < 1e-6
    np.testing.assert_allclose(fit.fit.energy, a, rtol=0, atol=1e-5 * np.abs(a).max())
    q = 5.0 * np.random.default_rng(7).normal(size=(200, N_COORDS))
    np.testing.assert_allclose(strain2_value(E1, fit.C, fit.R, fit.coords, q),
                               strain_energy_value(E1, fit.fit.energy, q), rtol=1e-9)


def test_fit_of_an_indefinite_energy_is_bounded_and_no_better_than_the_polynomial():
    """Samples of a quartic energy that is unbounded below (negative quartic coefficients): the
    general polynomial fits them exactly, the strain-2 fit cannot, and what it returns is >= 0 on
    large random draws; fit_strain2 and fit_strain2_factors agree."""
    E1, _, _ = _strain2(8)
    mask = energy_monomial_mask(N_COORDS, [], [4])
    a = np.where(mask, np.random.default_rng(9).normal(size=mask.size), 0.0)
    poly = ModalPolynomial(E1, *force_coefficients(a, N_COORDS))
    Q = np.random.default_rng(10).normal(size=(300, N_COORDS))
    B = poly.nonlinear_force(Q)
    exact = fit_strain_energy(Q, B, E1, include=mask, equations=COORDS, tikhonov=0.0)
    sos = fit_strain2_factors(Q, B, E1, include=mask, equations=COORDS)
    assert exact.relative_residual < 1e-10 < sos.fit.relative_residual
    q = 10.0 * np.random.default_rng(11).normal(size=(1000, N_COORDS))
    assert strain_energy_value(E1, sos.fit.energy, q).min() >= 0.0
    np.testing.assert_array_equal(fit_strain2(Q, B, E1, include=mask, equations=COORDS).energy,
                                  sos.fit.energy)


def test_include_other_than_the_fitted_coordinates_monomials_is_refused():
    E1, _, _ = _strain2(0)
    Q = np.random.default_rng(0).normal(size=(50, N_COORDS))
    with pytest.raises(ValueError, match="include"):
        fit_strain2(Q, np.zeros_like(Q), E1, include=energy_monomial_mask(N_COORDS, [3], [4]),
                    equations=COORDS)


def test_energy_form_needs_the_conservative_rom():
    from simulator.rom.settings import EnergyForm, IdentificationSettings, conservative_settings

    with pytest.raises(ValueError, match="energy_form"):
        IdentificationSettings(energy_form=EnergyForm.STRAIN2)
    assert conservative_settings(energy_form=EnergyForm.STRAIN2).energy_form is EnergyForm.STRAIN2
    with pytest.raises(TypeError, match="energy_form"):
        conservative_settings(energy_form="strain2")
