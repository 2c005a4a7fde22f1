"""The nonlinear model through FlexWing.fmu (fmpy) against the direct Python simulation of the
same tables: the same outputs at every communication step (the same code on the same data:
bit-identical is expected, 1e-12 of each output's range allowed), an elevon and a gust input
included, and a rollback through fmi2GetFMUstate / fmi2SetFMUstate repeating bit-identically.
Builds the FMU with the nonlinear integrated case (wing ROM identification): slow."""

import json
from pathlib import Path

import numpy as np
import pytest

from simulator.stability.cases import Case
from simulator.timesim.model import interpolate_data, time_model
from simulator.timesim.nonlinear_simulation import NonlinearSimulation, simulation
from simulator.timesim.tables_io import load_tables


@pytest.mark.slow
def test_nonlinear_fmu_equals_the_direct_simulation(tmp_path):
    from fmpy import extract, read_model_description

    from fmu.build import FmuSettings, build_fmu
    from fmu.host import Instance

    path = build_fmu(FmuSettings(speeds=(28.0, 32.0), cases=(Case.NONLINEAR_INTEGRATED,), default_speed=30.0),
                     tmp_path / "fmu")
    description = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(tmp_path / "unzipped"))
    speed, pitch_rate, dt = 30.5, 0.05, 0.01
    inputs = [{"elevon": 0.005 if k >= 20 else 0.0, "gust_velocity": 0.2 if 40 <= k < 60 else 0.0}
              for k in range(100)]
    inst = Instance(description, unzipped, "nonlinear", {"airspeed": speed, "initial_pitch_rate": pitch_rate,
                                                          "nonlinear": True, "rigid_body": True})
    names = inst.outputs

    def steps(first, last):
        inst.time = first * dt
        return np.array([inst.step(dt, inputs[k]) for k in range(first, last)])

    head = steps(0, 50)
    state = inst.fmu.getFMUstate()
    tail = steps(50, 100)
    inst.fmu.setFMUstate(state)
    repeat = steps(50, 100)
    inst.free()
    assert np.array_equal(repeat, tail)
    fmu_out = np.vstack([head, tail])

    resources = Path(unzipped) / "resources"
    config = json.loads((resources / "flexwing_fmu.json").read_text())
    a, b = load_tables(resources / config["tables"]["nonlinear_integrated"]["0"])[0]
    model = time_model(interpolate_data(a, b, speed))
    sim = simulation(model, x0=model.velocity_state("pitch", pitch_rate))
    assert isinstance(sim, NonlinearSimulation)
    direct = []
    for u in inputs:
        sim.set_inputs(u["elevon"], 0.0, u["gust_velocity"])
        sim.advance(sim.time + dt)                              # as the slave's doStep does
        direct.append(sim.outputs())
    direct = np.array(direct)
    cols = [model.output_names.index(n) for n in names]
    scale = np.maximum(np.abs(direct[:, cols]).max(axis=0), 1e-12)
    assert np.all(np.abs(fmu_out - direct[:, cols]) <= 1e-12 * scale)
