"""Driving FlexWing.fmu step by step through fmpy's FMI 2.0 co-simulation interface (scripts,
benchmarks and tests; ``fmpy.simulate_fmu`` runs whole simulations)."""

import numpy as np
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)


def recording_callbacks(record):
    """FMI callbacks whose logger calls ``record(status, message)`` (the message unformatted)."""
    def log(env, instance, status, category, message):
        record(int(status), message.decode("utf-8", "replace") if message else "")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks


class Instance:
    """One instance: parameters set in initialisation mode, outputs read after each step;
    ``logger(status, message)`` receives the FMU's log messages (None: fmpy prints them).  An
    initialisation the FMU refuses (fmi2Error: a bad parameter) frees the instance and raises
    fmpy's FMICallException."""

    def __init__(self, description, unzipped, name="flexwing", parameters=None, logger=None, logging_on=True):
        self.vr = {v.name: v.valueReference for v in description.modelVariables}
        self.outputs = [v.name for v in description.modelVariables if v.causality == "output"]
        self._output_vr = [self.vr[n] for n in self.outputs]
        self.fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                             modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        self.callbacks = None if logger is None else recording_callbacks(logger)   # kept alive with the instance
        self.fmu.instantiate(loggingOn=logging_on, callbacks=self.callbacks)
        try:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
            for key, value in (parameters or {}).items():
                if isinstance(value, bool):
                    self.fmu.setBoolean([self.vr[key]], [value])
                else:
                    self.fmu.setReal([self.vr[key]], [float(value)])
            self.fmu.exitInitializationMode()
        except Exception:
            self.fmu.freeInstance()
            raise
        self.time = 0.0

    def read(self):
        """(n_outputs,) the outputs, in ``self.outputs``' order."""
        return np.array(self.fmu.getReal(self._output_vr))

    def step(self, h, inputs=None):
        """Set ``inputs`` (name -> value), step by ``h`` [s], return the outputs."""
        if inputs:
            self.fmu.setReal([self.vr[k] for k in inputs], [float(v) for v in inputs.values()])
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h
        return self.read()

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
