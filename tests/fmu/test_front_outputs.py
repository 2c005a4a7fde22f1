"""The Linux front of FlexWing.fmu (fmu/error_front.c) answering fmi2GetReal of outputs from the
slave's buffer and calling the slave's do_step itself.

Reference: the slave's own get_real (through pythonfmu's binary), which must give the same
values bit for bit; fmi2Reset makes a new slave (pythonfmu), whose buffer the front must read
from then on (a fresh instance stepped the same way, bit-identical).  For the steps, pythonfmu's
fmi2DoStep: fmi2OK and the last successful time advanced, a refused step fmi2Discard with the
terminated flag and the last successful time at the step's start, a Python exception fmi2Fatal."""

import ctypes
import gc
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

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


def _status(inst):
    """(fmi2GetRealStatus(fmi2LastSuccessfulTime), fmi2GetBooleanStatus(fmi2Terminated)) of ``inst``."""
    fmu = inst.fmu
    t, term = ctypes.c_double(), ctypes.c_int()
    assert fmu.dll.fmi2GetRealStatus(fmu.component, 2, ctypes.byref(t)) == 0
    assert fmu.dll.fmi2GetBooleanStatus(fmu.component, 3, ctypes.byref(term)) == 0
    return t.value, bool(term.value)


def test_steps_call_the_slaves_do_step_with_pythonfmus_statuses(fmu_description, fmu_unzipped):
    messages = []
    inst = Instance(fmu_description, fmu_unzipped, "front_step", PARAMS,
                    logger=lambda status, message: messages.append((status, message)))
    try:
        for _ in range(5):
            inst.step(0.01)
        t, terminated = _status(inst)
        assert t == pytest.approx(0.05, abs=1e-12) and not terminated
        (slave,) = _slaves("front_step")
        # the front calls the do_step bound when the slave was made, not a lookup by name
        calls = []
        slave.do_step = lambda t, h: calls.append(t) or True
        try:
            y = inst.step(0.01)
        finally:
            del slave.do_step
        assert calls == [] and np.array_equal(y, slave._y) and slave._sim.time == pytest.approx(0.06, abs=1e-12)
        # a step from the wrong time is refused, its message reaches the host
        fmu = inst.fmu
        assert fmu.dll.fmi2DoStep(fmu.component, 0.5, 0.01, 1) == 2          # fmi2Discard
        assert _status(inst) == (0.5, True)
        assert [m for s, m in messages if s == 3 and "doStep at t = 0.5 s" in m]
    finally:
        inst.free()


def test_a_python_exception_in_a_step_is_fmi2fatal_and_the_host_lives(flexwing_fmu):
    """BaseException escapes the slave's handler (it catches Exception): the step must return
    fmi2Fatal with a message, and the instance be freed without harm to the host process."""
    script = textwrap.dedent(f"""
        import ctypes, gc, sys, tempfile
        from fmpy import extract, read_model_description
        sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
        from fmu.host import Instance
        d = read_model_description({str(flexwing_fmu)!r})
        u = extract({str(flexwing_fmu)!r}, unzipdir=tempfile.mkdtemp())
        messages = []
        inst = Instance(d, u, "fatal", {{"airspeed": 20.0}}, logger=lambda s, m: messages.append((s, m)))
        inst.step(0.01)
        slave = [o for o in gc.get_objects() if type(o).__name__ == "FlexWing" and hasattr(o, "_y")][0]
        class Boom:
            time = 0.01
            def set_inputs(self, *a):
                raise KeyboardInterrupt
        slave._sim = Boom()
        fmu = inst.fmu
        status = fmu.dll.fmi2DoStep(fmu.component, 0.01, 0.01, 1)
        inst.free()
        print(status, [m for s, m in messages if s == 4])
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "4 ['FlexWing: doStep raised a Python exception']", out.stdout
