"""FlexWing.fmu built once per test session (linear integrated and elastic cases at 17 and 20
m/s, at sea level and 1000 m)."""

import pytest


@pytest.fixture(scope="session")
def flexwing_fmu(tmp_path_factory):
    from fmu.build import FmuSettings, build_fmu

    return build_fmu(FmuSettings(speeds=(17.0, 20.0), altitudes=(0.0, 1000.0)), tmp_path_factory.mktemp("fmu"))


@pytest.fixture(scope="session")
def fmu_description(flexwing_fmu):
    from fmpy import read_model_description

    return read_model_description(str(flexwing_fmu))


@pytest.fixture(scope="session")
def fmu_unzipped(flexwing_fmu, tmp_path_factory):
    from fmpy import extract

    return extract(str(flexwing_fmu), unzipdir=str(tmp_path_factory.mktemp("fmu_unzipped")))
