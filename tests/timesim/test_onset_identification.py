"""The matrix pencil identification (simulator.timesim.identification) against analytic sums of
damped sinusoids.

References: the exact poles and amplitudes of the synthetic signals.  Noise-free, the pencil
recovers them to rounding (1e-8 relative: the SVD and eigenvalue solve of a Hankel matrix of
condition ~1e3).  With white noise of standard deviation 1e-3 of the dominant amplitude
(5 seeds), the Cramer-Rao bound of a damped sinusoid's frequency and growth rate over N = 500
samples of 10 s is about 2e-5 1/s (sqrt(12) sigma / (A T sqrt(N))); the matrix pencil is within
a small factor of it at this signal-to-noise ratio (Hua & Sarkar 1990, Figs. 3-6), so the
tolerances, 2e-3 1/s on the growth rate and 1e-3 relative on the frequency (1e-4 in damping
ratio), are about 100 times the bound and still 10 times tighter than the onset's needs
(0.005 in damping ratio)."""

import numpy as np
import pytest

from simulator.timesim.identification import dominant_mode, matrix_pencil

DT = 0.02
T = np.arange(500) * DT
# (growth rate [1/s], frequency [Hz], amplitude, phase [rad]): a short-period-like dominant mode,
# a faster decaying mode and a slow phugoid-like one
MODES = ((-0.05, 1.8, 1.0, 0.3), (-0.6, 4.1, 0.3, -1.0), (-0.01, 0.07, 0.2, 1.0))


def _signal(modes):
    return sum(a * np.exp(s * T) * np.cos(2 * np.pi * f * T + p) for s, f, a, p in modes)


def test_noise_free_sum_recovers_every_pole_and_amplitude():
    found = matrix_pencil(_signal(MODES), DT)
    assert len(found) == 3
    assert found[0].frequency_hz == pytest.approx(1.8)             # the largest energy first
    for s, f, a, p in MODES:
        m = min(found, key=lambda m: abs(m.frequency_hz - f))
        assert m.growth_rate == pytest.approx(s, rel=1e-8, abs=1e-9)
        assert m.frequency_hz == pytest.approx(f, rel=1e-8)
        assert 2 * abs(m.amplitude) == pytest.approx(a, rel=1e-7)  # a cos = a/2 (e^i + e^-i)
        assert np.angle(m.amplitude) == pytest.approx(p, abs=1e-7)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("sigma", [-0.05, 0.04])
def test_dominant_mode_under_noise(seed, sigma):
    rng = np.random.default_rng(seed)
    modes = ((sigma, 1.8, 1.0, 0.3),) + MODES[1:]
    y = _signal(modes) + 1e-3 * rng.standard_normal(T.size)
    m = dominant_mode(y, DT, rtol=1e-2)
    omega = 2 * np.pi * 1.8
    assert m.growth_rate == pytest.approx(sigma, abs=2e-3)
    assert m.frequency_hz == pytest.approx(1.8, rel=1e-3)
    assert m.damping_ratio == pytest.approx(-sigma / np.hypot(sigma, omega), abs=1e-4)


def test_a_real_decay_is_a_mode_of_zero_frequency():
    y = 2.0 * np.exp(-0.3 * T) + 0.1 * np.cos(2 * np.pi * 3.0 * T)
    m = dominant_mode(y, DT)
    assert m.frequency_hz == 0.0 and m.growth_rate == pytest.approx(-0.3, rel=1e-8)
    assert m.damping_ratio == pytest.approx(1.0)


@pytest.mark.parametrize("y, dt, says", [(np.ones(5), DT, "at least 8"), (np.r_[np.ones(20), np.nan], DT, "non-finite"),
                                         (np.zeros(50), DT, "zero"), (np.ones(50), 0.0, "dt")])
def test_bad_samples_are_refused(y, dt, says):
    with pytest.raises(ValueError, match=says):
        matrix_pencil(y, dt)
