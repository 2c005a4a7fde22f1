"""The ``flexwing`` command line.

Every command takes an optional model file (the built-in reference flying wing when omitted) and
``--json`` for machine-readable output on stdout. Every failure ends the command with one line on
stderr, ``flexwing: error: ...``, and no traceback:

* exit status 2: bad input -- the model file (naming the file, the field and the allowed range),
  an option (naming it and its range) or the output folder;
* exit status 1: a failed computation, naming the stage and the reason (non-convergence, a
  singular system); an unexpected internal error also ends so (``FLEXWING_TRACEBACK=1`` shows its
  traceback);
* exit status 130: interrupted (Ctrl-C).

Outputs are written atomically, and a failed run removes the output folders it created while
they are empty: nothing half-written is left behind.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable

import numpy as np

from simulator.model.toml_io import ModelError, load_model
from simulator.failures import OutputError, StageError, one_line, stage

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


class UsageError(ValueError):
    """A command-line option out of its range; the message names the option and the range."""


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (UsageError) instead of usage text and exit."""

    def error(self, message: str):
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _count(text: str) -> int:
    """A count option: an integer >= 1 (the upper end depends on the model, see _mode_limits)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def _mode_limits(stick) -> dict[str, int]:
    """Most modes with finite frequency: of the free-free model and of the clamped right wing
    (the rank of the mass matrix on the free DOFs, as simulator.structure.modal counts them)."""
    from simulator.model.aircraft import Role
    from simulator.structure.assembly import mass_matrix
    from simulator.structure.stick_model import component_mesh

    def rank(mass: np.ndarray) -> int:
        m = mass.toarray() if hasattr(mass, "toarray") else np.asarray(mass)
        d = np.abs(np.diag(m)).max()
        return int(np.sum(np.linalg.eigvalsh(0.5 * (m + m.T)) > 1e-13 * max(d, 1e-300)))

    wing = component_mesh(stick, Role.RIGHT_WING)
    clamped = mass_matrix(wing)
    clamped = (clamped.toarray() if hasattr(clamped, "toarray") else np.asarray(clamped))[6:, 6:]
    return {"free": rank(mass_matrix(stick.mesh)), "clamped": rank(clamped)}


def _check_counts(model, stick, counts: dict[str, tuple[int, str]]) -> None:
    limits = _mode_limits(stick)
    for option, (value, kind) in counts.items():
        if value > limits[kind]:
            what = "free-free model" if kind == "free" else "clamped right wing"
            raise UsageError(
                f"{option}: {value} is outside the allowed range [1, {limits[kind]}] (the modes "
                f"with finite frequency of the {what} of {model.source})"
            )


def _add_model_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "model",
        nargs="?",
        default=None,
        help="aircraft model file (TOML); the built-in reference flying wing when omitted",
    )
    parser.add_argument("--json", action="store_true", help="print JSON on stdout")


def _print(result: dict, as_json: bool, lines: Callable[[dict], list[str]]) -> None:
    if as_json:
        print(json.dumps(result, indent=2))
    else:
        print("\n".join(lines(result)))


def cmd_model_check(args: argparse.Namespace) -> int:
    from simulator.structure.inertia import mass_properties
    from simulator.structure.stick_model import build_stick_model

    from simulator.run import check_chain

    model = load_model(args.model)
    check_chain(model)
    with stage("mass properties"):
        props = mass_properties(build_stick_model(model).mesh)
    result = {
        "model": model.name,
        "mass_kg": props.mass,
        "cg_m": props.cg.tolist(),
        "inertia_kg_m2": {"Ixx": props.Ixx, "Iyy": props.Iyy, "Izz": props.Izz, "Ixz": props.Ixz},
        "wing_area_m2": model.wing_area,
    }

    def lines(r: dict) -> list[str]:
        i = r["inertia_kg_m2"]
        return [
            f"model        {r['model']}",
            f"mass         {r['mass_kg']:.4f} kg",
            "cg           [" + ", ".join(f"{c:.4f}" for c in r["cg_m"]) + "] m (x aft, y right, z up)",
            f"inertia      Ixx {i['Ixx']:.4f}  Iyy {i['Iyy']:.4f}  Izz {i['Izz']:.4f}  Ixz {i['Ixz']:.4f} kg m^2",
            f"wing area    {r['wing_area_m2']:.4f} m^2",
        ]

    _print(result, args.json, lines)
    return 0


def cmd_modes(args: argparse.Namespace) -> int:
    from simulator.structure.vibration import aircraft_frequencies

    from simulator.structure.modal import modal_analysis
    from simulator.structure.stick_model import build_stick_model
    from simulator.substructure.aircraft import assemble_aircraft

    from simulator.run import check_chain

    model = load_model(args.model)
    check_chain(model)  # what model check refuses, modes refuses too
    stick = build_stick_model(model)
    counts = {"--n-free": (args.n_free, "free"), "--n-clamped": (args.n_clamped, "clamped")}
    if not model.is_cantilever:
        counts["--n-wing-modes"] = (args.n_wing_modes, "clamped")
    _check_counts(model, stick, counts)
    with stage("natural frequencies"):
        result = aircraft_frequencies(model, n_free=args.n_free, n_clamped=args.n_clamped)
    if not model.is_cantilever:
        with stage("CMS free-free frequencies"):
            aircraft = assemble_aircraft(stick, n_wing_modes=args.n_wing_modes)
            n_cms = min(args.n_free, aircraft.n_coordinates)
            cms = modal_analysis(aircraft.stiffness, aircraft.mass, None, n_cms)
            result["cms_free_free_hz"] = np.round(cms.frequencies, 6).tolist()

    def lines(r: dict) -> list[str]:
        out = []
        for key, values in r.items():
            out.append(f"{key}:")
            out.extend(f"  {i + 1:3d}  {f:10.4f} Hz" for i, f in enumerate(values))
        return out

    _print(result, args.json, lines)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from simulator.run import report, run

    summary = run(args.scenario, args.out, quiet=args.quiet)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print("\n".join(report(summary)))
        print(f"summary written to {args.out}/summary.json")
    return 0


def _json_target(path: str | None) -> "Path | None":
    """The --json FILE of a command, checked before any computation (its folder must exist)."""
    from pathlib import Path

    from simulator.run import check_output_file

    if path is None:
        return None
    if not path.strip():
        raise OutputError("--json: the file must be named, got an empty string")
    return check_output_file(Path(path), "--json")


MAX_WORKERS = 256  # the local executor's range (simulator.stability.executor.LocalExecutor)


def _check_scheduler_address(address: str) -> None:
    """--scheduler: ``[tcp://]HOST:PORT`` with PORT in [1, 65535], checked before connecting."""
    rest = address.strip()
    if rest.startswith("tcp://"):
        rest = rest[len("tcp://"):]
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit() or not 1 <= int(port) <= 65535 or "/" in host:
        raise UsageError(f"--scheduler: {address!r} is not a scheduler address [tcp://]HOST:PORT "
                         "(PORT in [1, 65535]), e.g. tcp://127.0.0.1:8786")


def _stability_input(args: argparse.Namespace):
    """The model (file, or None for the built-in flying wing) and study settings of ``flexwing
    stability``: the positional file is a model when it has a ``[components]`` table, a
    scenario otherwise (the built-in flying wing with the study's defaults when omitted);
    ``--speeds`` and ``--altitude`` override either.  The settings are a StudySettings or, for
    a scenario with ``[preload]``, a PreloadScenario."""
    import dataclasses

    from simulator.flight.atmosphere import standard_atmosphere
    from simulator.scenario import PreloadScenario, is_model_file, load_scenario
    from simulator.stability.study import StudySettings

    if args.scenario is not None and not is_model_file(args.scenario):
        scenario = load_scenario(args.scenario)
        model_path, settings = scenario.model, scenario.settings
    else:
        model_path, settings = args.scenario, StudySettings()
    overrides = {}
    if args.speeds is not None:
        n = args.speeds[2]
        if not math.isfinite(n) or n != int(n):
            raise UsageError(f"--speeds: N must be an integer in [3, 2000], got {n:g}")
        overrides.update(speed_min=args.speeds[0], speed_max=args.speeds[1], n_speeds=int(n))
    if args.altitude is not None:
        if not -500.0 <= args.altitude <= 30000.0:
            raise UsageError(f"--altitude: {args.altitude:g} m is outside the allowed range [-500, 30000] m")
        key = "density" if isinstance(settings, PreloadScenario) else "altitude"
        overrides[key] = standard_atmosphere(args.altitude).density if key == "density" else args.altitude
    try:
        if isinstance(settings, PreloadScenario):
            settings = PreloadScenario(dataclasses.replace(settings.settings, **overrides), settings.tip_forces)
        else:
            settings = dataclasses.replace(settings, **overrides)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"--speeds/--altitude: {exc}") from None
    return model_path, settings


def _stability_lines(result: dict, ran: set[str]) -> list[str]:
    lines = [f"{'case':22s} {'critical speed':>15s} {'frequency':>10s}  branch"]
    for name, c in result["cases"].items():
        v, f = c.get("critical_speed_m_s"), c.get("frequency_hz")
        speed = f"{v:10.2f} m/s" if v is not None else "   none found"
        if name not in ran:
            speed = "       not run"
        freq = f"{f:7.3f} Hz" if f is not None else "         -"
        lines.append(f"{name:22s} {speed:>15s} {freq:>10s}  {c.get('branch') or '-'}")
    if result.get("pk_linear_elastic_m_s") is not None:
        lines.append(f"p-k, linear elastic    {result['pk_linear_elastic_m_s']:10.2f} m/s")
    return lines


def _preload_lines(result: dict) -> list[str]:
    lines = [f"{'tip force':>12s} {'tip defl./semispan':>19s} {'flutter speed':>14s} {'frequency':>10s}  branch"]
    for row in result["preload"]:
        v, f = row["flutter_speed_m_s"], row["flutter_frequency_hz"]
        speed = f"{v:10.2f} m/s" if v is not None else "    none found"
        freq = f"{f:7.3f} Hz" if f is not None else "         -"
        lines.append(f"{row['tip_force_N']:10.1f} N {row['tip_deflection_frac_semispan']:19.4f} {speed:>14s} "
                     f"{freq:>10s}  {row['flutter_branch'] or '-'}")
    return lines


def _plots_folder(args: argparse.Namespace):
    """(the ``--plots`` folder or None, the folders created for it: removed again on failure)."""
    from pathlib import Path

    from simulator.run import prepare_output

    if args.plots is None:
        return None, []
    if not args.plots.strip():
        raise UsageError("--plots: the plot folder must be named, got an empty string")
    plots = Path(args.plots)
    return plots, prepare_output(plots)


def _report(result: dict, lines: list[str], target, plots, written) -> int:
    """Write ``result`` to the JSON ``target`` (atomically, when given) and print ``lines``, the
    plots written and the elapsed time."""
    from simulator.archive import atomic_write

    if target is not None:
        text = json.dumps(result, indent=2).encode()
        atomic_write(target, lambda f: f.write(text))
    if written:
        lines.append(f"{len(written)} plots written to {plots}: " + ", ".join(p.name for p in written))
    lines.append(f"({result['elapsed_s']:.1f} s" + (f"; JSON written to {target})" if target else ")"))
    print("\n".join(lines))
    return 0


def cmd_stability(args: argparse.Namespace) -> int:
    import time

    from simulator.run import remove_empty
    from simulator.scenario import PreloadScenario
    from simulator.stability.study import run_study, summary

    target = _json_target(args.json)
    model_path, settings = _stability_input(args)
    preload = isinstance(settings, PreloadScenario)
    model = None if preload else load_model(model_path)
    if model is not None and model.is_cantilever:
        raise UsageError(f"stability: {model.source} is a cantilever wing; a speed sweep needs a free aircraft "
                         "(a centre body and two wings); a cantilever's flutter is a preload scenario's "
                         "([preload], see scenarios/)")
    if model is not None:
        from simulator.run import check_chain

        check_chain(model, density=settings.lattice)
    if args.workers > MAX_WORKERS:
        raise UsageError(f"--workers: {args.workers} is outside the allowed range [1, {MAX_WORKERS}]")
    if args.scheduler is not None:
        _check_scheduler_address(args.scheduler)
    from simulator.stability.executor import executor_for

    executor = executor_for(args.scheduler, args.workers)
    if args.scheduler is not None:
        try:  # refuse an unreachable scheduler before any computation
            executor.map(abs, [0])
        except (RuntimeError, OSError, ImportError) as exc:
            raise UsageError(f"--scheduler: {one_line(exc)}") from None
    t0 = time.perf_counter()
    try:
        if preload:
            from simulator.stability.preload import preload_study

            with stage("preload study"):
                points = preload_study(model_path, settings.tip_forces, settings.settings, executor)
            result = {"preload": [p.row() for p in points], "density_kg_m3": settings.settings.density,
                      "elapsed_s": time.perf_counter() - t0}
            lines = _preload_lines(result)
        else:
            with stage("stability study"):
                study = run_study(model, settings, executor=executor)
            result = summary(study)
            lines = _stability_lines(result, {c.value for c in settings.cases})
        written = []
        if plots is not None:
            from simulator.stability import plots as figures

            with stage("stability plots"):
                written = (figures.write_preload_plots(points, plots) if preload
                           else figures.write_plots(study, plots))
    except BaseException:
        remove_empty(created)
        raise
    return _report(result, lines, target, plots, written)


def _onset_lines(result: dict) -> list[str]:
    lines = [f"{'case':22s} {'eigenvalue':>11s} {'time domain':>12s} {'rel. diff':>10s} {'freq. diff':>10s}  above onset"]
    for name, c in result["cases"].items():
        lines.append(f"{name:22s} {c['eigen_m_s']:7.3f} m/s {c['time_domain_m_s']:8.3f} m/s {c['rel_diff']:10.2e} "
                     f"{c['freq_rel_diff']:10.2e}  {c['above_onset']}")
        for d in c["damping"]:
            lines.append(f"  damping ratio at {d['factor']:.2f} x onset ({d['speed_m_s']:.2f} m/s): eigenvalue "
                         f"{d['eigen_damping_ratio']:+.5f}, time domain {d['time_domain_damping_ratio']:+.5f}")
    return lines


def cmd_onset(args: argparse.Namespace) -> int:
    import time

    from simulator.run import remove_empty
    from simulator.scenario import PreloadScenario
    from simulator.timesim.onset import onset_study

    target = _json_target(args.json)
    model_path, settings = _stability_input(args)
    if isinstance(settings, PreloadScenario):
        raise UsageError(f"onset: {args.scenario} is a preload scenario; onset needs a stability scenario "
                         "(a free aircraft's speed sweep)")
    model = load_model(model_path)
    if model.is_cantilever:
        raise UsageError(f"onset: {model.source} is a cantilever wing; the onset of body-freedom flutter needs a "
                         "free aircraft (a centre body and two wings)")
    from simulator.run import check_chain

    check_chain(model, density=settings.lattice)
    plots, created = _plots_folder(args)
    t0 = time.perf_counter()
    try:
        with stage("time-domain onset"):
            onsets = onset_study(model, settings)
        result = {"cases": {c.value: o.to_json() for c, o in onsets.items()}, "elapsed_s": time.perf_counter() - t0}
        written = []
        if plots is not None:
            from simulator.timesim.onset_plots import write_onset_plots

            with stage("onset plots"):
                written = write_onset_plots(onsets, plots)
    except BaseException:
        remove_empty(created)
        raise
    return _report(result, _onset_lines(result), target, plots, written)


def cmd_fmu_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    from fmu.build import FmuSettings, build_fmu

    from simulator.run import check_chain, check_output_file, prepare_output, remove_empty

    if not str(args.out).strip():
        raise OutputError("--out: the output folder must be named, got an empty string")
    out = Path(args.out)
    model = load_model(args.model)  # bad model files are refused before the build
    if model.is_cantilever:
        raise UsageError(f"fmu build: {model.source} is a cantilever wing; the FMU's flight model needs a free "
                         "aircraft (a centre body and two wings)")
    check_chain(model)
    created = prepare_output(out)
    try:
        check_output_file(out / "FlexWing.fmu", "--out")
        with stage("FMU build"):
            path = build_fmu(FmuSettings(model=args.model), out)
    except BaseException:
        remove_empty(created)
        raise
    print(f"FMU written to {path}")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from simulator.recording import RecordingReadError, replay

    try:
        status = replay(args.file, web=args.web)  # a missing or non-recording file: OutputError
    except RecordingReadError as exc:
        raise UsageError(f"replay: {exc}") from None
    if status != 0:
        hint = "" if args.web else "; a native window needs a display, --web serves the viewer to a browser instead"
        print(f"flexwing: error: replay: the rerun viewer ended with status {status}{hint}", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _add_study_arguments(parser: argparse.ArgumentParser, plots: str) -> None:
    """SCENARIO, --json, --plots, --speeds and --altitude of the commands that run a stability
    study (``plots``: what --plots writes)."""
    parser.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO",
                        help="scenario file (TOML, see scenarios/) or aircraft model file (a TOML with "
                             "[components]); the built-in reference flying wing when omitted")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the result's JSON to FILE")
    parser.add_argument("--plots", metavar="DIR", default=None, help=f"write {plots} into DIR (created)")
    parser.add_argument("--speeds", nargs=3, type=float, default=None, metavar=("MIN", "MAX", "N"),
                        help="speed sweep [m/s], overriding the scenario's (default 18 57 60)")
    parser.add_argument("--altitude", type=float, default=None,
                        help="altitude [m], standard atmosphere, overriding the scenario's (default 0)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="flexwing",
        description="Body-freedom flutter of very flexible aircraft (nonlinear wing ROM, CMS, DLM).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    model = sub.add_parser("model", help="inspect an aircraft model")
    model_sub = model.add_subparsers(dest="model_command", required=True)
    check = model_sub.add_parser("check", help="validate a model and print its mass properties")
    _add_model_argument(check)
    check.set_defaults(func=cmd_model_check)

    modes = sub.add_parser("modes", help="natural frequencies: free-free aircraft and clamped wing")
    _add_model_argument(modes)
    modes.add_argument("--n-free", type=_count, default=20, help="free-free frequencies to print (default 20)")
    modes.add_argument("--n-clamped", type=_count, default=10, help="clamped-wing frequencies (default 10)")
    modes.add_argument("--n-wing-modes", type=_count, default=10,
                       help="interior (clamped) modes per wing in the CMS model (default 10)")
    modes.set_defaults(func=cmd_modes)

    run = sub.add_parser(
        "run",
        help="main job: mass, modes, wing ROM, 1 g statics; the stability study and its plots; "
             "time-domain runs below and above the flutter onset, recorded to MCAP and rrd",
    )
    run.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO",
                     help="scenario file (TOML, see scenarios/) or aircraft model file (a TOML with "
                          "[components]); the built-in flying wing's body-freedom-flutter study when omitted")
    run.add_argument("--out", default="out",
                     help="output folder (default ./out): summary.json, plots, recordings; the ROM is cached there")
    run.add_argument("--json", action="store_true", help="print the summary as JSON")
    run.add_argument("--quiet", action="store_true", help="no progress bars (none either when stderr is not a terminal)")
    run.set_defaults(func=cmd_run)

    stab = sub.add_parser(
        "stability",
        help="flutter and body-freedom flutter: the four cases (linear/nonlinear x elastic/integrated)",
    )
    _add_study_arguments(stab, "PNG root loci, V-g/V-f diagrams and trim curves")
    stab.add_argument("--workers", type=_count, default=1,
                      help="local worker processes for the per-speed work (default 1: in this process)")
    stab.add_argument("--scheduler", metavar="ADDRESS", default=None,
                      help="run the per-speed work on an existing Dask cluster (tcp://host:port; "
                           "needs the 'cluster' extra), with the same results")
    stab.set_defaults(func=cmd_stability)

    onset = sub.add_parser(
        "onset",
        help="body-freedom-flutter onset in the time domain (FMU simulations) against the eigenvalues",
    )
    _add_study_arguments(onset, "the PNG of the motion above the onset of each case")
    onset.set_defaults(func=cmd_onset)

    fmu = sub.add_parser("fmu", help="the FMI 2.0 co-simulation FMU of the flight model")
    fmu_sub = fmu.add_subparsers(dest="fmu_command", required=True)
    build = fmu_sub.add_parser("build", help="build FlexWing.fmu (pythonfmu)")
    build.add_argument("model", nargs="?", default=None,
                       help="aircraft model file (TOML); the built-in reference flying wing when omitted")
    build.add_argument("--out", default="out", help="output folder (default ./out)")
    build.set_defaults(func=cmd_fmu_build)

    rep = sub.add_parser("replay", help="open a recording (.rrd or .mcap) in the rerun viewer")
    rep.add_argument("file", help="recording written by flexwing (.rrd or .mcap)")
    rep.add_argument("--web", action="store_true",
                     help="serve the web viewer on loopback (http://127.0.0.1:9090) instead of a window")
    rep.set_defaults(func=cmd_replay)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns the exit status (0, or 1, 2, 130 as in the module docstring)."""
    try:
        args = build_parser().parse_args(argv)
        np.set_printoptions(precision=5, suppress=True)
        return int(args.func(args))
    except (ModelError, OutputError, UsageError) as exc:
        _error(str(exc))
        return EXIT_BAD_INPUT
    except StageError as exc:
        _error(str(exc))
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("flexwing: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:
        if os.environ.get("FLEXWING_TRACEBACK"):
            raise
        _error(f"internal error: {one_line(exc)} (FLEXWING_TRACEBACK=1 shows the traceback)")
        return EXIT_FAILED


def _error(message: str) -> None:
    print("flexwing: error: " + " ".join(message.split()), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
