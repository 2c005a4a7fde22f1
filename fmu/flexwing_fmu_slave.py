"""The FlexWing co-simulation slave (pythonfmu): the time-domain flight model of
:mod:`simulator.timesim` about the trims tabulated in the FMU's resources (linear for the
linear cases, nonlinear for the nonlinear ones).

Resources (next to this file in the FMU): ``flexwing_fmu.json`` (the build settings, the cases
and their table files, the number of elastic outputs), ``tables_<case>.npz``
(:mod:`simulator.timesim.tables_io`) and the ``simulator`` package.  Inputs are perturbations
from the trim, held over each communication step (zero-order hold), the outputs are the trim
values plus the perturbation.

Failures.  No Python exception leaves an FMI call: pythonfmu 0.7's binary turns one into
fmi2Fatal and releases the instance's Python objects then, so that fmi2FreeInstance releases
them a second time (the host crashes after a few such instances).  The slave logs its errors
with status fmi2Error instead; on Linux the FMU's library (``fmu/error_front.c``, in front of
pythonfmu's binary) then returns fmi2Error from that call, where pythonfmu's binary alone
returns fmi2OK.  The parameters are checked when the initialisation ends: a bad one (or a
model that cannot be built) is logged, naming the parameter and its allowed range,
fmi2ExitInitializationMode returns fmi2Error (pythonfmu's binary alone: fmi2OK), and the
instance is marked failed: every fmi2DoStep then logs the message again and returns fmi2Discard
(fmi2GetBooleanStatus(fmi2Terminated) true), the outputs are NaN, and the host can free the
instance; other instances are unaffected.  A step that fails (a state no longer finite, say)
fails so too: the host keeps the run up to that step.

Memory.  The binary runs this file's code again at every instantiation and puts the resources
path on ``sys.path`` each time: the FMU's script (``flexwing_fmu_entry.py``) only imports this
module, so no new class is made per instance, and each instance removes the copies of its
resources path beyond the first.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:
    sys.path.insert(0, str(_HERE))

_PARAMETERS = (
    ("airspeed", "m/s", "true airspeed of the trimmed level flight"),
    ("trim_altitude", "m", "altitude of the trimmed flight (standard atmosphere; between two tabulated altitudes "
                           "the model is interpolated linearly), the altitude output at the start"),
    ("initial_pitch_rate", "rad/s", "initial perturbation: pitch rate at the start time"),
    ("initial_q1_rate", "1/s", "initial perturbation: rate of the first elastic coordinate q[1]"),
)
_INPUTS = (
    ("elevon", "rad", "symmetric elevon deflection from the trim, trailing edge down"),
    ("thrust", "N", "thrust from the trim"),
    ("gust_velocity", "m/s", "vertical gust velocity (up) at the foremost point of the wing, "
                             "convected aft at the airspeed"),
)


class _BadParameter(ValueError):
    """A parameter outside its range (the message names it)."""


def _between_altitudes(lower, upper, t: float):
    """The tables (per speed) a fraction ``t`` of the way from the altitude of ``lower`` to that of
    ``upper`` (the same speeds): every matrix, coefficient and trim value linear in the altitude,
    as :func:`simulator.timesim.model.interpolate_data` makes them linear in the speed."""
    import dataclasses

    from simulator.timesim.model import interpolate_data

    def blend(a, b):             # interpolate_data's fraction is (speed - a.speed) / (b.speed - a.speed)
        return interpolate_data(dataclasses.replace(a, speed=0.0), dataclasses.replace(b, speed=1.0), t)

    return [dataclasses.replace(blend(a, b), speed=a.speed) for a, b in zip(lower, upper)]


_DL = []


def _dl():
    """(dlopen, dlsym, dlclose, the front's two attach function types, the table of the running
    interpreter's C functions the front calls do_step with) through ctypes, found once; None
    where the C library has no RTLD_NOLOAD (not Linux) or no dlopen."""
    if not _DL:
        import ctypes
        import ctypes.util
        import os

        try:
            if not hasattr(os, "RTLD_NOLOAD"):
                raise OSError("no RTLD_NOLOAD")
            lib = ctypes.CDLL(ctypes.util.find_library("dl") or None)
            dlopen, dlsym, dlclose = lib.dlopen, lib.dlsym, lib.dlclose
            dlopen.restype, dlopen.argtypes = ctypes.c_void_p, (ctypes.c_char_p, ctypes.c_int)
            dlsym.restype, dlsym.argtypes = ctypes.c_void_p, (ctypes.c_void_p, ctypes.c_char_p)
            dlclose.argtypes = (ctypes.c_void_p,)
            attach = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_size_t,
                                      ctypes.POINTER(ctypes.c_uint), ctypes.POINTER(ctypes.c_uint))
            attach_step = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                                           ctypes.POINTER(ctypes.c_void_p))
            api = ctypes.pythonapi          # the interpreter running this slave
            functions = (api.PyGILState_Ensure, api.PyGILState_Release, api.PyFloat_FromDouble,
                         api.PyObject_CallFunctionObjArgs, api.PyObject_IsTrue, api.Py_DecRef,
                         api.PyErr_Clear, api.PyList_Size)
            table = (ctypes.c_void_p * len(functions))(*(ctypes.cast(f, ctypes.c_void_p) for f in functions))
            _DL.append((dlopen, dlsym, dlclose, attach, attach_step, table))
        except (OSError, AttributeError):
            _DL.append(None)
    return _DL[0]


class FlexWing(Fmi2Slave):
    """Aeroelastic flight model of the flexible flying wing about a trim."""

    author = "flexwing"
    description = ("Flexible flying wing in symmetric flight: aeroelastic model about the trim, "
                   "linear or with the wings' geometric nonlinearity and large pitch (structure, "
                   "rigid body, Roger unsteady aerodynamics), elevon, thrust and convected vertical "
                   "gust inputs")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if self.resources:                 # pythonfmu's binary inserted it again: keep one
            while sys.path.count(self.resources) > 1:
                sys.path.remove(self.resources)
        self._failure = None
        here = Path(self.resources) if self.resources else _HERE
        self._config = json.loads((here / "flexwing_fmu.json").read_text())
        self._here = here
        cfg = self._config
        self.airspeed = float(cfg["default_speed"])
        self.trim_altitude = float(cfg["altitudes"][0])
        self.nonlinear = False
        self.rigid_body = True
        self.initial_pitch_rate = 0.0
        self.initial_q1_rate = 0.0
        self.elevon = self.thrust = self.gust_velocity = 0.0
        self.trim_elevon = self.trim_thrust = self.trim_alpha = 0.0
        self._names = list(cfg["outputs"]["names"])
        # the outputs of the last step, written in place (never rebound: on Linux the FMU's
        # library reads fmi2GetReal of outputs straight from this buffer, see _attach_front)
        self._y = np.zeros(len(self._names))
        self._sim = None
        for name, unit, desc in _PARAMETERS:
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=desc))
        self.register_variable(Boolean("nonlinear", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="linearised about the nonlinear trim (wing ROMs' "
                                                   "tangent, deformed lattice) instead of the linear one"))
        self.register_variable(Boolean("rigid_body", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="rigid-body motion (surge, heave, pitch) included; "
                                                   "else the free aircraft's elastic modes only"))
        for name, unit, desc in _INPUTS:
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous, description=desc))
        for name, desc in (("trim_alpha", "angle of attack of the trim [rad]"),
                           ("trim_elevon", "elevon deflection of the trim [rad]"),
                           ("trim_thrust", "thrust of the trim [N]")):
            self.register_variable(Real(name, causality=Fmi2Causality.calculatedParameter,
                                        variability=Fmi2Variability.fixed, description=desc))
        self._output_index = {}          # value reference -> position in self._y
        self._read_plans = {}            # tuple of value references -> positions (get_real)
        for i, (name, desc) in enumerate(zip(self._names, cfg["outputs"]["descriptions"])):
            var = Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                       description=desc, getter=(lambda i=i: self._y[i]), setter=None)
            self.register_variable(var)
            self._output_index[var.value_reference] = i
        self._take = None
        self._attach_front()

    def _attach_front(self) -> bool:
        """Hand the outputs' buffer to the FMU's library when it is the front of
        ``fmu/error_front.c`` (Linux) making this instance: fmi2GetReal of output variables is then
        answered from the buffer without a call into Python (the values are those get_real would
        return).  Elsewhere (pythonfmu's binary alone, the slave run directly) nothing changes.
        The library is looked up among those the host has loaded (RTLD_NOLOAD) and released
        again, so that the host's unloading of the FMU still unloads it."""
        import ctypes
        import os

        dl = _dl()
        if not self.resources or dl is None:
            return False
        dlopen, dlsym, dlclose, attach_type, attach_step_type, api = dl
        vrs = list(self._output_index)
        refs = (ctypes.c_uint * len(vrs))(*vrs)
        pos = (ctypes.c_uint * len(vrs))(*(self._output_index[vr] for vr in vrs))
        for lib in sorted((Path(self.resources).parent / "binaries" / "linux64").glob("*.so")):
            handle = dlopen(os.fsencode(lib), os.RTLD_NOLOAD | os.RTLD_LAZY)
            if not handle:
                continue
            try:
                address = dlsym(handle, b"flexwing_front_attach")
                if not address:
                    continue
                if not attach_type(address)(self._y.ctypes.data, len(vrs), refs, pos):
                    return False
                address = dlsym(handle, b"flexwing_front_attach_step")
                if address:
                    # the bound method and the queue, held here while the front may use them
                    self._front_step = self.do_step
                    attach_step_type(address)(id(self._front_step), id(self.log_queue), api)
                return True
            finally:
                dlclose(handle)
        return False

    # -- parameters -> model ---------------------------------------------------------------
    def _fail(self, message: str):
        raise _BadParameter(message)

    def _tables(self):
        from simulator.timesim.tables_io import load_tables

        cfg = self._config
        case = ("nonlinear" if self.nonlinear else "linear") + ("_integrated" if self.rigid_body else "_elastic")
        if case not in cfg["tables"]:
            self._fail(f"FlexWing: nonlinear = {self.nonlinear}, rigid_body = {self.rigid_body}: case "
                       f"{case} not built into this FMU (built: {sorted(cfg['tables'])})")
        alts = cfg["altitudes"]
        h = self.trim_altitude

        def at(a):
            return load_tables(self._here / cfg["tables"][case][str(alts.index(a))])[0]

        match = [a for a in alts if abs(a - h) <= 1e-6 * max(1.0, abs(a))]
        if match:
            return at(match[0])
        below, above = [a for a in alts if a < h], [a for a in alts if a > h]
        if not below or not above:
            self._fail(f"FlexWing: parameter trim_altitude = {h!r} m outside the tabulated altitudes "
                       f"[{min(alts):g}, {max(alts):g}] m")
        return _between_altitudes(at(max(below)), at(min(above)), (h - max(below)) / (min(above) - max(below)))

    def _build(self):
        from simulator.timesim.model import interpolate_data, time_model

        for name in ("airspeed", "trim_altitude", "initial_pitch_rate", "initial_q1_rate"):
            if not math.isfinite(getattr(self, name)):
                self._fail(f"FlexWing: parameter {name} = {getattr(self, name)!r} must be finite")
        tables = self._tables()
        speeds = [d.speed for d in tables]
        v = self.airspeed
        if not speeds[0] <= v <= speeds[-1]:
            self._fail(f"FlexWing: parameter airspeed = {v!r} m/s outside the tabulated trims "
                       f"[{speeds[0]:g}, {speeds[-1]:g}] m/s")
        i = int(np.clip(np.searchsorted(speeds, v), 1, max(len(speeds) - 1, 1)))
        data = tables[speeds.index(v)] if v in speeds else interpolate_data(tables[i - 1], tables[i], v)
        model = time_model(data, altitude=self.trim_altitude)
        x0 = np.zeros(model.system.n_states)
        if self.initial_pitch_rate != 0.0:
            if "pitch" not in data.coordinates:
                self._fail("FlexWing: parameter initial_pitch_rate must be 0 without the rigid body")
            x0 += model.velocity_state("pitch", self.initial_pitch_rate)
        x0 += model.velocity_state(data.coordinates[data.n - data.n_elastic], self.initial_q1_rate)
        self.trim_alpha, self.trim_elevon, self.trim_thrust = data.alpha, data.elevon, data.thrust
        return model, x0

    def _update_outputs(self):
        if self._take is None:
            # positions of the FMU's outputs among the model's (an elastic output the case
            # does not have reads the appended zero); None when they are the model's, in order
            names = self._sim.model.output_names
            pos = {n: i for i, n in enumerate(names)}
            take = np.array([pos.get(n, len(names)) for n in self._names])
            self._take = False if list(names) == self._names else take
            self._padded = np.zeros(len(names) + 1)
        if self._take is False:
            np.copyto(self._y, self._sim.outputs())
            return
        self._padded[:-1] = self._sim.outputs()
        np.take(self._padded, self._take, out=self._y)

    def get_real(self, vrs):
        """The values of ``vrs``; the outputs straight from the last step's list (the host reads
        them all after every step: one lookup per call instead of a getter per variable), any
        other Real through pythonfmu's getters."""
        key = tuple(vrs)
        plan = self._read_plans.get(key, False)
        if plan is False:
            if not all(vr in self._output_index for vr in key):
                return super().get_real(vrs)
            plan = [self._output_index[vr] for vr in key]
            # all the outputs in their order (None): the list itself
            self._read_plans[key] = plan = None if plan == list(range(len(self._names))) else plan
        y = self._y.tolist()
        return y if plan is None else [y[i] for i in plan]

    # -- FMI ---------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time, tolerance):
        self._start = float(start_time)

    def _failed(self, message: str) -> bool:
        """Mark the instance failed (module docstring): log ``message``, outputs NaN; False."""
        self._failure = message
        self._sim = None
        self._y[:] = math.nan
        self.log(message, Fmi2Status.error)
        return False

    def exit_initialization_mode(self):
        from simulator.timesim.nonlinear_simulation import simulation

        try:
            model, x0 = self._build()
            # the nonlinear integration when the case's tables carry the nonlinear terms
            self._sim = simulation(model, start_time=getattr(self, "_start", 0.0), x0=x0)
            self._sim.set_inputs(self.elevon, self.thrust, self.gust_velocity)
            self._update_outputs()
        except _BadParameter as exc:
            self._failed(str(exc))
        except Exception as exc:           # noqa: BLE001 -- nothing may reach pythonfmu's binary
            self._failed(f"FlexWing: the model could not be built: {type(exc).__name__}: {exc}")

    def do_step(self, current_time, step_size):
        sim = self._sim
        if sim is None:                    # failed (then _sim is None too) or not initialised
            if self._failure is not None:
                self.log(f"{self._failure} (the initialisation failed: the instance does not step)",
                         Fmi2Status.error)
            else:
                self.log("FlexWing: doStep before a successful initialisation", Fmi2Status.error)
            return False
        try:
            if abs(current_time - sim.time) > 1e-9 * max(1.0, abs(current_time)):
                self.log(f"FlexWing: doStep at t = {current_time!r} s, the model is at {sim.time!r} s",
                         Fmi2Status.error)
                return False
            elevon, thrust, gust = self.elevon, self.thrust, self.gust_velocity
            if not math.isfinite(elevon + thrust + gust):    # one test for the three on the fast path
                bad = [n for n in ("elevon", "thrust", "gust_velocity") if not math.isfinite(getattr(self, n))]
                if bad:
                    for name in bad:
                        self.log(f"FlexWing: input {name} = {getattr(self, name)!r} must be finite",
                                 Fmi2Status.error)
                    return False
            sim.set_inputs(elevon, thrust, gust)
            sim.advance(sim.time + step_size)
            if self._take is False:        # the model's outputs in the FMU's order: one copy
                np.copyto(self._y, sim.outputs())
            else:
                self._update_outputs()
            return True
        except Exception as exc:           # noqa: BLE001 -- nothing may reach pythonfmu's binary
            return self._failed(f"FlexWing: doStep at t = {current_time!r} s failed: {type(exc).__name__}: {exc}")

    def terminate(self):
        # the model and its exponential cache go now: pythonfmu's variable getters hold the
        # instance in reference cycles, so it is freed only by the next garbage collection
        self._sim = None

    def _get_fmu_state(self):
        state = super()._get_fmu_state()
        state["_outputs"] = self._y.tolist()
        state["_simulation"] = None if self._sim is None else self._sim.snapshot()
        state["_failure"] = self._failure
        return state

    def _set_fmu_state(self, state):
        state = dict(state)
        outputs = state.pop("_outputs")
        snap = state.pop("_simulation")
        super()._set_fmu_state(state)
        self._y[:] = outputs
        if snap is not None and self._sim is not None:
            self._sim.restore(snap)
