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
slave's.  The interleaved run makes the FMU ("raw") and the direct simulation side by side and
steps them in turns, ``--block`` communication steps at a time (which goes first alternating), so
that both see the same moments of a shared machine: the headline ratio is its FMU time over its
direct time.  After one untimed run of each, the five runs are repeated ``--repeats`` times in
rotating order; a ratio is the median over the repeats (the interleaved one with its quartiles;
``*_separate_runs``: the raw run's time over the direct run's of the same repeat), and the
real-time factors and per-step figures are those of the fastest separate runs; process time is
reported too.

    real_time_factor    simulated seconds per wall-clock second through the FMU (fastest run)
    fmu_overhead_ratio  the FMU's time over the direct simulation's, interleaved (median over the repeats)
    steps_per_s         communication steps per wall-clock second through the FMU (fastest run)

Usage: ``python benchmarks/realtime.py [--json] [--fmu FlexWing.fmu] [--step 0.01]
[--duration 20] [--speed 30] [--repeats 11] [--block 50]``; without ``--fmu`` the FMU is built first (identifies the wing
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


def _fmu_stepper(description, unzipped, speed, pitch_rate, step, y, host="raw"):
    """The FMU made and initialised: (advance(k0, k1), free).  ``advance`` takes steps k0..k1-1
    (from t = k0 step), reading every output after each into ``y[k]``.  ``host`` "raw": the
    binary's fmi2DoStep and fmi2GetReal as fmpy loaded and typed them (``FMU2Slave.dll``), called
    with arrays allocated once and their status checked here, as a compiled master calls them;
    "api": fmpy's ``FMU2Slave.doStep`` / ``getReal``, which also log-check every call in Python
    and build their ctypes arrays and lists each time."""
    import ctypes

    from fmpy.fmi2 import fmi2True

    from fmu.host import Instance

    inst = Instance(description, unzipped, "realtime", {"airspeed": speed, "initial_pitch_rate": pitch_rate,
                                                        "nonlinear": True, "rigid_body": True})
    fmu, outputs = inst.fmu, [inst.vr[n] for n in inst.outputs]
    vr = (ctypes.c_uint * len(outputs))(*outputs)
    values = (ctypes.c_double * len(outputs))()
    view = np.frombuffer(values, dtype=np.float64)
    do_step, get_real, c, n_out = fmu.dll.fmi2DoStep, fmu.dll.fmi2GetReal, fmu.component, len(outputs)

    def raw(k0, k1):
        t = k0 * step
        for k in range(k0, k1):
            if do_step(c, t, step, fmi2True) or get_real(c, vr, n_out, values):
                raise RuntimeError(f"FlexWing.fmu: step {k} at t = {t} s did not return fmi2OK")
            t = (k + 1) * step
            y[k] = view

    def api(k0, k1):
        t = k0 * step
        for k in range(k0, k1):
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            t = (k + 1) * step
            y[k] = fmu.getReal(outputs)

    return (raw if host == "raw" else api), inst.free, inst.outputs


def _slave_stepper(unzipped, speed, pitch_rate, step, y):
    """The FMU's Python slave (``resources/flexwing_fmu_slave.py``) driven by its own methods,
    without pythonfmu's binary: the parameters set, exit_initialization_mode; (advance, free),
    ``advance`` calling do_step and get_real of every output at each step.  Against the "raw"
    run: the binary's cost; against the direct run: the slave's own Python."""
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

    def advance(k0, k1):
        t = k0 * step
        for k in range(k0, k1):
            if not slave.do_step(t, step):
                raise RuntimeError(f"the slave's step {k} at t = {t} s failed")
            t = (k + 1) * step
            y[k] = slave.get_real(vrs)

    return advance, slave.terminate


def _direct_stepper(unzipped, speed, pitch_rate, step, y):
    """:func:`simulator.timesim.nonlinear_simulation.simulation` on the FMU's own tables:
    (advance, names of the outputs, internal step), ``advance`` calling set_inputs, advance and
    outputs at each communication step."""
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

    def advance(k0, k1):
        for k in range(k0, k1):
            sim.set_inputs(0.0, 0.0, 0.0)
            sim.advance((k + 1) * step)
            y[k] = sim.outputs()

    return advance, list(model.output_names), sim.h


def _timed(advance, n_steps):
    """(wall [s], process [s]) of ``advance(0, n_steps)``."""
    w0, p0 = _clocks()
    advance(0, n_steps)
    w1, p1 = _clocks()
    return w1 - w0, p1 - p0


def _fmu_run(description, unzipped, speed, pitch_rate, step, n_steps, host="raw"):
    """The FMU stepped ``n_steps`` times: (wall [s], process [s], outputs (n_steps, n_out), output
    names)."""
    y = np.empty((n_steps, len(description.outputs)))
    advance, free, names = _fmu_stepper(description, unzipped, speed, pitch_rate, step, y, host)
    wall, process = _timed(advance, n_steps)
    free()
    return wall, process, y, names


def _slave_run(unzipped, speed, pitch_rate, step, n_steps, n_out):
    """The slave stepped ``n_steps`` times without the binary: (wall [s], process [s], outputs)."""
    y = np.empty((n_steps, n_out))
    advance, free = _slave_stepper(unzipped, speed, pitch_rate, step, y)
    wall, process = _timed(advance, n_steps)
    free()
    return wall, process, y


def _direct_run(unzipped, speed, pitch_rate, step, n_steps, n_out):
    """The direct simulation stepped ``n_steps`` times: (wall [s], process [s], outputs, output
    names, internal step [s])."""
    y = np.empty((n_steps, n_out))
    advance, names, h = _direct_stepper(unzipped, speed, pitch_rate, step, y)
    wall, process = _timed(advance, n_steps)
    return wall, process, y, names, h


def _interleaved_run(description, unzipped, speed, pitch_rate, step, n_steps, block):
    """The FMU ("raw" host) and the direct simulation made side by side and stepped in turns,
    ``block`` communication steps at a time, which of the two goes first alternating from block
    to block: (the FMU's wall time [s], the direct simulation's [s]), each summed over its
    blocks.  Both see the same moments of a shared machine, so that load which changes over
    seconds cancels from their ratio."""
    n_out = len(description.outputs)
    yf, yd = np.empty((n_steps, n_out)), np.empty((n_steps, n_out))
    fmu_advance, free, _ = _fmu_stepper(description, unzipped, speed, pitch_rate, step, yf)
    direct_advance, _, _ = _direct_stepper(unzipped, speed, pitch_rate, step, yd)
    total = {"fmu": 0.0, "direct": 0.0}
    pair = (("fmu", fmu_advance), ("direct", direct_advance))
    for b, k0 in enumerate(range(0, n_steps, block)):
        k1 = min(n_steps, k0 + block)
        for name, advance in (pair if b % 2 == 0 else pair[::-1]):
            t0 = time.perf_counter()
            advance(k0, k1)
            total[name] += time.perf_counter() - t0
    free()
    return total["fmu"], total["direct"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--fmu", type=Path, help="a built FlexWing.fmu with the nonlinear integrated case")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s] (default 0.01)")
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    ap.add_argument("--speed", type=float, default=30.0, help="airspeed [m/s] (default 30)")
    ap.add_argument("--pitch-rate", type=float, default=0.02, help="initial pitch rate [rad/s]")
    ap.add_argument("--repeats", type=int, default=11, help="repeats of the five runs (default 11)")
    ap.add_argument("--block", type=int, default=50,
                    help="communication steps per turn in the interleaved run (default 50)")
    args = ap.parse_args(argv)
    if args.repeats < 1 or args.block < 1:
        ap.error("--repeats and --block must be at least 1")
    from fmpy import extract, read_model_description

    with tempfile.TemporaryDirectory(prefix="flexwing_realtime_") as tmp:
        path = args.fmu if args.fmu is not None else _build(Path(tmp))
        description = read_model_description(str(path))
        unzipped = extract(str(path), unzipdir=str(Path(tmp) / "unzipped"))
        n = int(round(args.duration / args.step))
        n_out = len(description.outputs)
        v, p, h = args.speed, args.pitch_rate, args.step
        runs = {"raw": lambda: _fmu_run(description, unzipped, v, p, h, n, "raw"),
                "api": lambda: _fmu_run(description, unzipped, v, p, h, n, "api"),
                "slave": lambda: _slave_run(unzipped, v, p, h, n, n_out),
                "direct": lambda: _direct_run(unzipped, v, p, h, n, n_out),
                "interleaved": lambda: _interleaved_run(description, unzipped, v, p, h, n, args.block)}
        for run in runs.values():          # warm-up: imports, caches
            run()
        order = list(runs)
        times = {k: [] for k in runs}
        best = {}
        for r in range(args.repeats):      # the order rotates, so that no kind always runs first
            for k in order[r % len(order):] + order[:r % len(order)]:
                res = runs[k]()
                if k == "interleaved":
                    times[k].append(res[0] / res[1])
                    continue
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
    separate = np.array(times["raw"]) / np.array(times["direct"])
    api_ratios = np.array(times["api"]) / np.array(times["direct"])
    q1, median, q3 = (float(v) for v in np.percentile(times["interleaved"], [25, 50, 75]))
    out = {"real_time_factor": simulated / fw, "fmu_overhead_ratio": median, "steps_per_s": n / fw,
           "fmu_overhead_ratio_quartiles": [q1, q3],
           "fmu_overhead_ratio_separate_runs": float(np.median(separate)),
           "fmu_overhead_ratio_fastest_runs": fw / dw,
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
        print(f"  FMU overhead ratio {out['fmu_overhead_ratio']:.3f} (median of {args.repeats} interleaved runs, "
              f"quartiles {q1:.3f}-{q3:.3f}; separate runs {out['fmu_overhead_ratio_separate_runs']:.3f}, "
              f"fastest runs {out['fmu_overhead_ratio_fastest_runs']:.3f}, process time "
              f"{out['fmu_overhead_ratio_process']:.3f}), {out['fmu_overhead_us_per_step']:.0f} us per step; "
              f"outputs differ by {difference:.1e} of their range")
    return 0


if __name__ == "__main__":
    sys.exit(main())
