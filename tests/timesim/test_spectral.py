"""Matrix functions by the eigen-decomposition (simulator.timesim.spectral) against independent
references.

References: the power series of phi_k summed in exact rational arithmetic (fractions, 60 terms,
truncation below 1e-30 for |z| <= 5); scipy's ``expm`` of the augmented block matrix whose first
block row is ``[e^{Ah}, h phi1(Ah) B, h^2 phi2(Ah) B, ...]`` (Al-Mohy and Higham 2011); the
closed-form exponential of a Jordan block, ``exp([[0, 1], [0, 0]] h) = [[1, h], [0, 1]]``.
"""

from fractions import Fraction
from math import factorial

import numpy as np
import pytest
import scipy.linalg

from simulator.timesim.discretisation import DerivativeInputSystem, Propagator
from simulator.timesim.exponential import ExponentialStepper
from simulator.timesim.spectral import phi_functions, spectrum


def _series(z: complex, k: int, terms: int = 60) -> complex:
    """phi_k(z) = sum_j z^j / (j + k)! in exact rational arithmetic (z's parts as fractions)."""
    zr, zi = Fraction(z.real), Fraction(z.imag)
    pr, pi = Fraction(1), Fraction(0)          # z^j
    sr, si = Fraction(0), Fraction(0)
    for j in range(terms):
        c = Fraction(1, factorial(j + k))
        sr, si = sr + c * pr, si + c * pi
        pr, pi = pr * zr - pi * zi, pr * zi + pi * zr
    return complex(float(sr), float(si))


@pytest.mark.parametrize("z", [0.0, 1e-9, -1e-9, 0.5, 0.999, 1.0, 1.001, -1.0, -0.999, 2.0, -3.0,
                               1j, 0.7 + 0.7j, -0.2 + 0.99j, -4.0 + 3.0j, 0.3 - 2.5j])
def test_phi_functions_match_the_exact_series(z):
    """Relative error below 1e-14 of phi_0..phi_3, both sides of |z| = 1 where the evaluation
    changes from the series to the recurrence (the recurrence's cancellation is largest there)."""
    got = phi_functions(np.array([z]), 3)
    for k in range(4):
        ref = _series(complex(z), k)
        assert abs(got[k][0] - ref) <= 1e-14 * abs(ref), (k, got[k][0], ref)


def test_phi_functions_of_large_arguments_match_the_closed_form():
    """|z| >> 1 (stiff lag states over a long step): phi_1 = (e^z - 1) / z, phi_2 = (e^z - 1 - z) / z^2."""
    z = np.array([-400.0, -50.0 + 200.0j, 30.0, 0.0 + 80.0j])
    _, p1, p2 = phi_functions(z, 2)
    np.testing.assert_allclose(p1, (np.exp(z) - 1) / z, rtol=1e-14)
    np.testing.assert_allclose(p2, (np.exp(z) - 1 - z) / z**2, rtol=1e-13)


def _augmented_reference(a, b, h, k_max):
    """[e^{Ah}, h phi1 B, ..., h^k phi_k B] from expm of [[A, B, 0..], [0, 0, I, ..], ...]."""
    nx, m = b.shape
    size = nx + k_max * m
    w = np.zeros((size, size))
    w[:nx, :nx] = a
    w[:nx, nx:nx + m] = b
    for j in range(1, k_max):
        w[nx + (j - 1) * m:nx + j * m, nx + j * m:nx + (j + 1) * m] = np.eye(m)
    e = scipy.linalg.expm(w * h)[:nx]
    return [e[:, :nx]] + [e[:, nx + j * m:nx + (j + 1) * m] for j in range(k_max)]


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_spectrum_functions_match_expm_of_the_augmented_matrix(seed):
    """Random stable 12-state systems with complex pairs (an oscillator-like spectrum from 0.1
    to 400 1/s) at step lengths from 1e-5 to 1 s: within 1e-11 of each matrix's largest entry."""
    rng = np.random.default_rng(seed)
    nx, m = 12, 3
    lam = np.concatenate([-rng.uniform(0.1, 400.0, 4),
                          (-rng.uniform(0.1, 5.0, 4) + 1j * rng.uniform(1.0, 60.0, 4))])
    blocks = [np.array([[x]]) for x in lam[:4].real] + \
             [np.array([[x.real, x.imag], [-x.imag, x.real]]) for x in lam[4:]]
    t = rng.standard_normal((nx, nx)) + 3 * np.eye(nx)          # well-conditioned eigenvectors
    a = t @ scipy.linalg.block_diag(*blocks) @ np.linalg.inv(t)
    b = rng.standard_normal((nx, m))
    spec = spectrum(a)
    assert spec is not None and spec.pairs.size == 4 and spec.real.size == 4
    coef = spec.coefficients(b)
    for h in (1e-5, 3.7e-3, 0.01, 0.25, 1.0):
        ref = _augmented_reference(a, b, h, 3)
        w = spec.weights(h, 3)
        got = [spec.apply(w[0][:, None] * spec.coefficients(np.eye(nx)))] + \
              [spec.apply(w[k][:, None] * coef) for k in (1, 2, 3)]
        for g, r in zip(got, ref):
            assert np.abs(g - r).max() <= 1e-11 * np.abs(r).max()


def test_defective_matrix_falls_back_to_the_matrix_exponential():
    """A Jordan block has no eigenvector basis: no spectrum, and the propagator stays exact."""
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    assert spectrum(a) is None
    sys = DerivativeInputSystem(a, np.array([[0.0], [1.0]]), np.zeros((2, 1)), np.zeros((2, 1)))
    prop = Propagator(sys)
    assert prop.spectrum is None
    phi, gu, _ = prop.matrices(0.7)
    np.testing.assert_allclose(phi, [[1.0, 0.7], [0.0, 1.0]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(gu[:, 0], [0.7**2 / 2, 0.7], rtol=1e-14)   # double integrator


def test_stepper_matrices_are_those_of_the_augmented_exponentials():
    """The ETDRK4 step's matrices by the spectrum equal those by the augmented matrix exponentials
    (the stepper with its spectrum removed), within 1e-11 of each matrix's largest entry, and one
    nonlinear step agrees to the same level."""
    rng = np.random.default_rng(7)
    n = 3
    k = np.diag([40.0, 900.0, 5000.0])
    c = 0.01 * k
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-k, -c]])
    b0 = rng.standard_normal((2 * n, 2))
    sys = DerivativeInputSystem(a, b0, 0.1 * b0, np.zeros((2 * n, 2)))
    coupling = np.vstack([np.zeros((n, n)), np.eye(n)])

    def load(xi):
        return -50.0 * xi**3

    fast = ExponentialStepper(sys, coupling, load)
    assert fast.propagator.spectrum is not None
    slow = ExponentialStepper(sys, coupling, load)
    slow.propagator.spectrum = None
    slow._spectral = None
    for h in (1e-4, 0.0037, 0.02):
        for g, r in zip(fast.matrices(h), slow.matrices(h)):
            assert np.abs(g - r).max() <= 1e-11 * np.abs(r).max()
        x0 = np.array([0.3, -0.1, 0.02, 0.0, 1.0, -2.0])
        u, r = np.array([0.1, -0.2]), np.array([1.0, 0.5])
        np.testing.assert_allclose(fast.step(x0, h, u, r), slow.step(x0, h, u, r), rtol=1e-11, atol=1e-12)
