"""The flying wing's time-domain model (linear integrated case) at 24 and 36 m/s, 20 % either
side of the seed paper's body-freedom-flutter speed of this case (30.0 m/s, short-period branch;
shared/reference/benchmarks.md), built once per session."""

import pytest


@pytest.fixture(scope="session")
def linear_trim_model(flying_wing):
    from simulator.stability.study import StudySettings, linear_rom, study_trim_model

    model, stick = flying_wing
    return study_trim_model(model, linear_rom(model, stick), StudySettings())


@pytest.fixture(scope="session")
def integrated_tables(linear_trim_model):
    """TimeModelData of the linear integrated case at 24 and 36 m/s, sea level."""
    from simulator.stability.cases import Case
    from simulator.timesim.assemble import time_model_tables

    return time_model_tables(linear_trim_model, Case.LINEAR_INTEGRATED, (24.0, 36.0))


@pytest.fixture(scope="session")
def nonlinear_trim_model(flying_wing, flying_wing_rom):
    from simulator.stability.study import StudySettings, study_trim_model

    model, _ = flying_wing
    return study_trim_model(model, flying_wing_rom, StudySettings())


@pytest.fixture(scope="session")
def nonlinear_tables(nonlinear_trim_model):
    """TimeModelData of the nonlinear integrated case at 28 and 32 m/s, sea level (either side
    of the body-freedom-flutter onset of this case, 30.02 m/s)."""
    from simulator.stability.cases import Case
    from simulator.timesim.assemble import time_model_tables

    return time_model_tables(nonlinear_trim_model, Case.NONLINEAR_INTEGRATED, (28.0, 32.0))
