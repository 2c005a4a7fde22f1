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
    from fmpy.fmi2 import FMU2Slave

    from fmu.build import FmuSettings, build_fmu

    path = build_fmu(FmuSettings(speeds=(28.0, 32.0), cases=(Case.NONLINEAR_INTEGRATED,), default_speed=30.0),
                     tmp_path / "fmu")
    description = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(tmp_path / "unzipped"))
    speed, pitch_rate, dt = 30.5, 0.05, 0.01
    inputs = [{"elevon": 0.005 if k >= 20 else 0.0, "gust_velocity": 0.2 if 40 <= k < 60 else 0.0}
              for k in range(100)]
    vr = {v.name: v.valueReference for v in description.modelVariables}
    names = [v.name for v in description.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName="nonlinear")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["airspeed"], vr["initial_pitch_rate"]], [speed, pitch_rate])
    fmu.setBoolean([vr["nonlinear"], vr["rigid_body"]], [True, True])
    fmu.exitInitializationMode()

    def steps(first, last):
        out = []
        for k in range(first, last):
            fmu.setReal([vr["elevon"], vr["gust_velocity"]], [inputs[k]["elevon"], inputs[k]["gust_velocity"]])
            fmu.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
            out.append(fmu.getReal([vr[n] for n in names]))
        return np.array(out)

    head = steps(0, 50)
    state = fmu.getFMUstate()
    tail = steps(50, 100)
    fmu.setFMUstate(state)
    repeat = steps(50, 100)
    fmu.terminate()
    fmu.freeInstance()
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
