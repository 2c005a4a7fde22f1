"""The Linux front of FlexWing.fmu (fmu/error_front.c) answering fmi2GetReal of outputs from the
slave's buffer.

Reference: the slave's own get_real (through pythonfmu's binary), which must give the same
values bit for bit; fmi2Reset makes a new slave (pythonfmu), whose buffer the front must read
from then on (a fresh instance stepped the same way, bit-identical)."""

import gc

import numpy as np

from fmu.host import Instance

PARAMS = {"airspeed": 20.0, "initial_pitch_rate": 0.02, "initial_q1_rate": 0.3}


def _slaves(name):
    """The FMU's Python slaves of instance ``name`` in this process (the host loads the FMU here)."""
    return [o for o in gc.get_objects()
            if type(o).__name__ == "FlexWing" and getattr(o, "instance_name", None) == name and hasattr(o, "_y")]


def test_outputs_come_from_the_slaves_buffer_and_other_reals_from_python(fmu_description, fmu_unzipped):
    inst = Instance(fmu_description, fmu_unzipped, "front_buffer", PARAMS)
    try:
        for k in range(15):
            inst.step(0.01, {"elevon": 0.001 * k})
        (slave,) = _slaves("front_buffer")
        through_python = np.array(slave.get_real(list(inst._output_vr)))
        from_front = inst.read()
        assert np.array_equal(from_front, through_python) and np.array_equal(from_front, slave._y)
        # with the slave's get_real replaced, outputs alone still read the buffer; a request
        # with a parameter in it goes through pythonfmu's binary to the slave
        slave.get_real = lambda vrs: [7.0] * len(vrs)
        try:
            assert np.array_equal(inst.read(), through_python)
            mixed = inst.fmu.getReal([inst._output_vr[0], inst.vr["airspeed"]])
            assert mixed == [7.0, 7.0]
        finally:
            del slave.get_real
        # only while the front makes an instance does it take a buffer
        assert slave._attach_front() is False
        after = inst.step(0.01)
        assert np.array_equal(after, np.array(slave.get_real(list(inst._output_vr))))
        assert not np.array_equal(after, from_front)
    finally:
        inst.free()


def test_after_fmi2reset_the_outputs_are_the_new_slaves(fmu_description, fmu_unzipped):
    fresh = Instance(fmu_description, fmu_unzipped, "front_fresh", PARAMS)
    reference = np.array([fresh.step(0.01, {"gust_velocity": 0.05 * k}) for k in range(12)])
    fresh.free()

    inst = Instance(fmu_description, fmu_unzipped, "front_reset", {**PARAMS, "airspeed": 17.0})
    try:
        for k in range(20):
            inst.step(0.01, {"elevon": 0.002})
        fmu = inst.fmu
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for key, value in PARAMS.items():
            fmu.setReal([inst.vr[key]], [value])
        fmu.exitInitializationMode()
        inst.time = 0.0
        again = np.array([inst.step(0.01, {"gust_velocity": 0.05 * k}) for k in range(12)])
        assert np.array_equal(again, reference)
    finally:
        inst.free()
