"""Speed of the nonlinear time-domain flying wing: FlexWing.fmu through fmpy against the direct
Python simulation at the same communication steps.

The nonlinear integrated case (wing ROMs, large pitch attitude; :mod:`simulator.timesim.
nonlinear`) near its body-freedom-flutter onset (30 m/s, sea level) flies free after an
initial pitch rate, its outputs read at every communication step.  The FMU is stepped through
the binary's FMI 2.0 functions as fmpy loaded them: fmi2DoStep, then fmi2GetReal of every output
into arrays allocated once, as a compiled master calls them (the headline ratio: what packaging
the model as an FMU costs); also through fmpy's ``FMU2Slave.doStep`` / ``getReal``, which wrap
each call in Python and build their ctypes arrays and lists every time (``*_fmpy_api``: that
Python host's own cost on top).
The direct run is :func:`simulator.timesim.nonlinear_simulation.simulation` on the FMU's own
tables (set_inputs, advance, outputs); the slave run drives the FMU's Python slave by its own
methods without pythonfmu's binary, which splits the overhead into the binary's part and the
slave's.  After one untimed run of each, the four are run
``--repeats`` times in rotating order (the machine may be shared: neighbouring runs see the
same load); an overhead ratio is the median over the repeats of the FMU's wall-clock time over
the direct run's of the same repeat, with its quartiles, and the real-time factors are those of
the fastest runs; process time is reported too.

    real_time_factor    simulated seconds per wall-clock second through the FMU (fastest run)
    fmu_overhead_ratio  the FMU's time over the direct simulation's (median over the repeats)
    steps_per_s         communication steps per wall-clock second through the FMU (fastest run)

Usage: ``python benchmarks/realtime.py [--json] [--fmu FlexWing.fmu] [--step 0.01]
[--duration 20] [--speed 30]``; without ``--fmu`` the FMU is built first (identifies the wing
ROM: a few minutes).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _build(out: Path) -> Path:
    from fmu.build import FmuSettings, build_fmu
    from simulator.stability.cases import Case

    return build_fmu(FmuSettings(speeds=(28.0, 30.0, 32.0), cases=(Case.NONLINEAR_INTEGRATED,),
                                 default_speed=30.0), out)


def _clocks():
    return time.perf_counter(), time.process_time()


def _fmu_run(description, unzipped, speed, pitch_rate, step, n_steps, host="raw"):
    """Step the FMU ``n_steps`` times, reading every output after each step: (wall [s], process
    [s], outputs (n_steps, n_out), output names).  ``host`` "raw": the binary's fmi2DoStep and
    fmi2GetReal as fmpy loaded and typed them (``FMU2Slave.dll``), called with arrays allocated
    once and their status checked here, as a compiled master calls them; "api": fmpy's
    ``FMU2Slave.doStep`` / ``getReal``, which also log-check every call in Python and build
    their ctypes arrays and lists each time."""
    import ctypes

    from fmpy.fmi2 import fmi2True

    from fmu.host import Instance

    inst = Instance(description, unzipped, "realtime", {"airspeed": speed, "initial_pitch_rate": pitch_rate,
                                                        "nonlinear": True, "rigid_body": True})
    fmu, outputs = inst.fmu, [inst.vr[n] for n in inst.outputs]
    y = np.empty((n_steps, len(outputs)))
    vr = (ctypes.c_uint * len(outputs))(*outputs)
    values = (ctypes.c_double * len(outputs))()
    view = np.frombuffer(values, dtype=np.float64)
    do_step, get_real, c, n_out = fmu.dll.fmi2DoStep, fmu.dll.fmi2GetReal, fmu.component, len(outputs)
    w0, p0 = _clocks()
    t = 0.0
    if host == "raw":
        for k in range(n_steps):
            if do_step(c, t, step, fmi2True) or get_real(c, vr, n_out, values):
                raise RuntimeError(f"FlexWing.fmu: step {k} at t = {t} s did not return fmi2OK")
            t = (k + 1) * step
            y[k] = view
    else:
        for k in range(n_steps):
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            t = (k + 1) * step
            y[k] = fmu.getReal(outputs)
    w1, p1 = _clocks()
    inst.free()
    return w1 - w0, p1 - p0, y, inst.outputs


def _slave_run(unzipped, speed, pitch_rate, step, n_steps):
    """The FMU's Python slave (``resources/flexwing_fmu_slave.py``) driven by its own methods,
    without pythonfmu's binary: set the parameters, exit_initialization_mode, then do_step and
    get_real of every output at each step.  Against the "raw" run: the binary's cost; against
    the direct run: the slave's own Python."""
    resources = str(Path(unzipped) / "resources")
    if resources not in sys.path:
        sys.path.insert(0, resources)
    from flexwing_fmu_slave import FlexWing

    slave = FlexWing(instance_name="realtime", resources=resources)
    slave.airspeed, slave.initial_pitch_rate, slave.nonlinear, slave.rigid_body = speed, pitch_rate, True, True
    slave.setup_experiment(0.0, None, None)
    slave.exit_initialization_mode()
    if slave._failure is not None:
        raise RuntimeError(slave._failure)
    vrs = list(slave._output_index)
    y = np.empty((n_steps, len(vrs)))
    w0, p0 = _clocks()
    t = 0.0
    for k in range(n_steps):
        if not slave.do_step(t, step):
            raise RuntimeError(f"the slave's step {k} at t = {t} s failed")
        t = (k + 1) * step
        y[k] = slave.get_real(vrs)
    w1, p1 = _clocks()
    slave.terminate()
    return w1 - w0, p1 - p0, y


def _direct_run(unzipped, speed, pitch_rate, step, n_steps):
    from simulator.timesim.model import interpolate_data, time_model
    from simulator.timesim.nonlinear_simulation import NonlinearSimulation, simulation
    from simulator.timesim.tables_io import load_tables

    resources = Path(unzipped) / "resources"
    config = json.loads((resources / "flexwing_fmu.json").read_text())
    tables, _ = load_tables(resources / config["tables"]["nonlinear_integrated"]["0"])
    speeds = [d.speed for d in tables]
    i = int(np.clip(np.searchsorted(speeds, speed), 1, len(speeds) - 1))
    data = tables[speeds.index(speed)] if speed in speeds else interpolate_data(tables[i - 1], tables[i], speed)
    model = time_model(data)
    sim = simulation(model, x0=model.velocity_state("pitch", pitch_rate))
    assert isinstance(sim, NonlinearSimulation)
    y = np.empty((n_steps, len(model.output_names)))
    w0, p0 = _clocks()
    for k in range(n_steps):
        sim.set_inputs(0.0, 0.0, 0.0)
        sim.advance((k + 1) * step)
        y[k] = sim.outputs()
    w1, p1 = _clocks()
    return w1 - w0, p1 - p0, y, list(model.output_names), sim.h


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--fmu", type=Path, help="a built FlexWing.fmu with the nonlinear integrated case")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s] (default 0.01)")
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    ap.add_argument("--speed", type=float, default=30.0, help="airspeed [m/s] (default 30)")
    ap.add_argument("--pitch-rate", type=float, default=0.02, help="initial pitch rate [rad/s]")
    ap.add_argument("--repeats", type=int, default=11, help="repeats of the four runs (default 11)")
    args = ap.parse_args(argv)
    from fmpy import extract, read_model_description

    with tempfile.TemporaryDirectory(prefix="flexwing_realtime_") as tmp:
        path = args.fmu if args.fmu is not None else _build(Path(tmp))
        description = read_model_description(str(path))
        unzipped = extract(str(path), unzipdir=str(Path(tmp) / "unzipped"))
        n = int(round(args.duration / args.step))
        runs = {"raw": lambda: _fmu_run(description, unzipped, args.speed, args.pitch_rate, args.step, n, "raw"),
                "api": lambda: _fmu_run(description, unzipped, args.speed, args.pitch_rate, args.step, n, "api"),
                "slave": lambda: _slave_run(unzipped, args.speed, args.pitch_rate, args.step, n),
                "direct": lambda: _direct_run(unzipped, args.speed, args.pitch_rate, args.step, n)}
        for run in runs.values():          # warm-up: imports, caches
            run()
        order = list(runs)
        times = {k: [] for k in runs}
        best = {}
        for r in range(args.repeats):      # the order rotates, so that no kind always runs first
            for k in order[r % len(order):] + order[:r % len(order)]:
                res = runs[k]()
                times[k].append(res[0])
                best[k] = res if k not in best or res[0] < best[k][0] else best[k]
    fw, fp, fy, fnames = best["raw"]
    aw, ap_, _, _ = best["api"]
    dw, dp, dy, dnames, h = best["direct"]
    sw = best["slave"][0]
    cols = [dnames.index(name) for name in fnames]
    scale = np.maximum(np.abs(dy[:, cols]).max(axis=0), 1e-12)
    difference = float((np.abs(fy - dy[:, cols]) / scale).max())
    simulated = n * args.step
    ratios = np.array(times["raw"]) / np.array(times["direct"])
    api_ratios = np.array(times["api"]) / np.array(times["direct"])
    q1, median, q3 = (float(v) for v in np.percentile(ratios, [25, 50, 75]))
    out = {"real_time_factor": simulated / fw, "fmu_overhead_ratio": median, "steps_per_s": n / fw,
           "fmu_overhead_ratio_quartiles": [q1, q3], "fmu_overhead_ratio_fastest_runs": fw / dw,
           "fmu_overhead_ratio_fmpy_api": float(np.median(api_ratios)),
           "fmu_overhead_ratio_fmpy_api_fastest_runs": aw / dw,
           "real_time_factor_process": simulated / fp, "fmu_overhead_ratio_process": fp / dp,
           "direct_real_time_factor": simulated / dw, "fmu_overhead_us_per_step": 1e6 * (fw - dw) / n,
           "fmpy_api_overhead_us_per_step": 1e6 * (aw - dw) / n,
           "fmu_binary_us_per_step": 1e6 * (fw - sw) / n, "slave_python_us_per_step": 1e6 * (sw - dw) / n,
           "communication_step_s": args.step,
           "internal_step_s": h, "simulated_s": simulated, "speed_m_s": args.speed,
           "max_output_difference": difference}
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        print(f"nonlinear integrated flying wing at {args.speed:g} m/s, {simulated:g} s simulated, "
              f"communication step {args.step:g} s, internal step {h:g} s")
        print(f"  through the FMU (fmpy): real-time factor {out['real_time_factor']:.1f} "
              f"(process time {out['real_time_factor_process']:.1f}), {out['steps_per_s']:.0f} steps/s")
        print(f"  direct Python:          real-time factor {out['direct_real_time_factor']:.1f}")
        print(f"  of the overhead per step: pythonfmu's binary {out['fmu_binary_us_per_step']:.1f} us (doStep and "
              f"getReal), the slave's Python {out['slave_python_us_per_step']:.1f} us (fastest runs)")
        print(f"  through fmpy's FMU2Slave.doStep / getReal: overhead ratio {out['fmu_overhead_ratio_fmpy_api']:.3f} "
              f"(median; fastest runs {out['fmu_overhead_ratio_fmpy_api_fastest_runs']:.3f}), "
              f"{out['fmpy_api_overhead_us_per_step']:.0f} us per step")
        print(f"  FMU overhead ratio {out['fmu_overhead_ratio']:.3f} (median of {args.repeats} pairs, quartiles "
              f"{q1:.3f}-{q3:.3f}; fastest runs {out['fmu_overhead_ratio_fastest_runs']:.3f}, process time "
              f"{out['fmu_overhead_ratio_process']:.3f}), {out['fmu_overhead_us_per_step']:.0f} us per step; "
              f"outputs differ by {difference:.1e} of their range")
    return 0


if __name__ == "__main__":
    sys.exit(main())
