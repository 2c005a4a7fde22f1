"""The nonlinear elastic case of the flying wing from the wing ROMs against the full nonlinear FE
model (simulator/stability/linearise.py and fe_linearise.py; benchmarks/rom_flutter_vs_fe.py).

Reference: the corotational FE model of the whole aircraft, trimmed with the same loads
(simulator/flight/fe_trim.py) and linearised about its own trimmed shape with its tangent
stiffness and tangent modes, on the same lattice, DLM, trim-load terms and Roger fit.  The
flutter speed and frequency from the ROMs must agree with it within 2 % (the issue's tolerance;
measured +0.2 % in speed, -0.6 % in frequency on the reference flying wing)."""

import numpy as np
import pytest

from simulator.flight.condition import FlightCondition
from simulator.flight.fe_trim import trim_fe
from simulator.flight.trim import TrimVariant, trim
from simulator.stability.cases import Case, case_model, critical_crossing, sweep_case
from simulator.stability.fe_linearise import fe_linearise
from simulator.stability.linearise import LinearisationSettings, linearise
from simulator.stability.study import StudySettings, study_trim_model, trim_sweep

# m/s around the flutter speed (49 m/s); 1.25 m/s apart: between 49 and 51.5 m/s the flutter
# root's frequency crosses the neighbouring 25 Hz root's, and 2.5 m/s steps lost the branch
SPEEDS = np.linspace(44.0, 54.0, 9)


@pytest.fixture(scope="module")
def models(flying_wing, flying_wing_rom):
    model, _ = flying_wing
    tm = study_trim_model(model, flying_wing_rom, StudySettings())
    lin = LinearisationSettings()
    roms = trim_sweep(tm, TrimVariant.NONLINEAR_ROM, SPEEDS, 0.0)
    rom = [linearise(tm, s, lin) for s in roms]
    n = rom[0].n - 3
    fe_states = [trim_fe(tm, FlightCondition(float(v)), s) for v, s in zip(SPEEDS, roms)]
    fe = [fe_linearise(tm, s, n, lin) for s in fe_states]
    return rom, fe


@pytest.mark.slow
def test_rom_flutter_is_the_fe_models(models):
    rom, fe = ([case_model(f, Case.NONLINEAR_ELASTIC) for f in fm] for fm in models)
    r, f = critical_crossing(sweep_case(rom)), critical_crossing(sweep_case(fe))
    assert r.velocity == pytest.approx(f.velocity, rel=0.02)
    assert r.frequency == pytest.approx(f.frequency, rel=0.02)


def test_nonlinear_model_has_no_stiff_roots(flying_wing, flying_wing_rom):
    """The condensed coordinates (the spanwise, tip-attachment and centre-body ones, 350 Hz and
    up on their own, and the modes above 60 Hz) add no root: every oscillatory root of A(V) of
    the nonlinear integrated model at 30 m/s lies below 1.2 x 60 Hz (the tangent at the trim
    moves the kept modes by a few per cent)."""
    model, _ = flying_wing
    tm = study_trim_model(model, flying_wing_rom, StudySettings())
    state = trim(tm, FlightCondition(30.0), TrimVariant.NONLINEAR_ROM)
    lam = np.linalg.eigvals(linearise(tm, state).state_space().A)
    assert np.abs(lam.imag).max() / (2 * np.pi) < 1.2 * LinearisationSettings().condense_above_hz
