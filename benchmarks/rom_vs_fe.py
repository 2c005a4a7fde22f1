"""Nonlinear wing ROM against the full nonlinear FE: accuracy on held-out loads and speed.

    python benchmarks/rom_vs_fe.py            # tapered test wing, human-readable report
    python benchmarks/rom_vs_fe.py --json     # machine-readable summary
    python benchmarks/rom_vs_fe.py --model simulator/model/data/flying_wing.toml

The identification loads are the aerodynamic loads of mode-shape combinations (Eq. 7): the
vortex-lattice loads of the deformed wing with ``--model``, and for the tapered test wing the
strip-theory stand-in of ``tests/rom/strip_aero.py`` (lift ~ chord (alpha0 + twist), moment about
the elastic axis); pass any ``aero_load(shape (n, 6)) -> (n, 6)`` to :func:`run_benchmark` to use
another.  The held-out cases (``VALIDATION_LOADS`` and the frozen ``TEST_LOADS`` there, each case
tagged with its "set") are distributed follower lift with pitching moments, chordwise loads and
point loads along the span; "in_training" says whether a case's load is (to a cosine of 0.999)
one of the training loads.  ``--seeds N`` identifies with the training draws seed 0..N-1 and
reports each one's worst errors per set ("worst_by_seed").  ``--oracle`` also refits the cubic on
the training states plus the FE states of the held-out loads themselves ("oracle_worst"): no
training design can do better than that fit in this basis, so it separates what the cubic form
and the basis can carry from what the training loads miss.  ``--oracle-case NAME
[--oracle-weight K]`` refits with K copies of one held-out load's FE states ("weighted_oracle":
that case's twist error per level and the others' worst): whether the form carries the case at
any weight.  ``--conservative`` measures the
conservative (strain-energy) ROM of :mod:`simulator.rom.energy` instead of the regression ROM
(``--energy-form strain2``: its bounded second-order strain form, :mod:`simulator.rom.energy_sos`).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import sys
import time
from pathlib import Path

import numpy as np

from simulator.rom.identify import IdentificationSettings, fit_rom, identify_rom, solve_training_states
from simulator.rom.settings import EnergyForm, conservative_settings
from simulator.rom.model import RomNonConvergenceError
from simulator.rom.validation import compare_static, compare_tangent_frequencies, scale_to_tip_deflection
from simulator.structure.assembly import Constraints
from simulator.structure.mesh import BeamMesh

ROOT = Path(__file__).resolve().parents[1]


def _load_module(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _strip():
    """The strip-theory stand-in and the held-out load builder (tests/rom/strip_aero.py)."""
    return _load_module("rom_strip_aero", ROOT / "tests" / "rom" / "strip_aero.py")


def test_wing():
    """(mesh, fixed DOFs, node chords [m]) of the tapered test wing of tests/rom/wings.py."""
    wings = _load_module("rom_wings", ROOT / "tests" / "rom" / "wings.py")
    w = wings.tapered_wing()
    return w.mesh, w.fixed, w.chord


def flying_wing(path: str | None):
    """(mesh, fixed, node chords, vortex-lattice test loads of Eq. 7) of the right wing of a
    model file, clamped at its root node."""
    from simulator.aero.air_loads import wing_test_load
    from simulator.model.aircraft import Role
    from simulator.model.toml_io import load_model
    from simulator.structure.stick_model import build_stick_model, component_mesh

    model = load_model(path)
    mesh = component_mesh(build_stick_model(model), Role.RIGHT_WING)
    comp = model.component(Role.RIGHT_WING)
    chord = np.interp(np.abs(mesh.nodes[:, 1]), comp.stations, comp.chord)
    return mesh, Constraints.clamped(mesh, 0).fixed, chord, wing_test_load(model)


def _micro_benchmark(rom, repeats: int = 5000) -> float:
    """Force + analytic tangent evaluation time [us]."""
    q = np.full(rom.n_modes, 1e-3)
    for _ in range(200):
        rom.force_and_tangent(q)
    t0 = time.perf_counter()
    for _ in range(repeats):
        rom.force_and_tangent(q)
    return (time.perf_counter() - t0) / repeats * 1e6


def held_out_loads(mesh: BeamMesh, chord: np.ndarray) -> dict[str, tuple[str, np.ndarray]]:
    """The held-out follower loads (n_nodes, 6) by name, with their set ("validation" | "test")."""
    strip = _strip()
    out = {}
    for set_name, loads in (("validation", strip.VALIDATION_LOADS), ("test", strip.TEST_LOADS)):
        for name, kw in loads.items():
            out[name] = (set_name, strip.span_load(mesh, chord=chord, **kw))
    return out


def max_cosine(load: np.ndarray, training: np.ndarray) -> float:
    """Largest |cosine| between a load (n_nodes, 6) and the training loads (c, n_nodes, 6)."""
    a = np.asarray(load, float).ravel()
    T = np.asarray(training, float).reshape(len(training), -1)
    return float(np.max(np.abs(T @ a) / (np.linalg.norm(T, axis=1) * np.linalg.norm(a) + 1e-300)))


def held_out_cases(mesh: BeamMesh, fixed: np.ndarray, rom, held_out: dict, fractions,
                   training_loads: np.ndarray) -> tuple[list, float, float]:
    """(case rows of the JSON summary, FE solve time [s], ROM solve time [s]) of each held-out
    load scaled to each tip deflection fraction."""
    cases, fe_s, rom_s = [], 0.0, 0.0
    for name, (set_name, f) in held_out.items():
        cos = max_cosine(f, training_loads)
        for frac in fractions:
            scaled = scale_to_tip_deflection(mesh, fixed, f, frac)
            try:
                c = compare_static(mesh, fixed, rom, scaled)
            except RomNonConvergenceError as exc:  # the ROM found no equilibrium: a failed case
                cases.append({"name": f"{name} @ {frac:.0%} tip deflection", "set": set_name,
                              "tip_deflection_frac_semispan": frac, "rom_failure": str(exc),
                              "rel_error_deflection": None, "rel_error_twist": None,
                              "rel_error_foreshortening": None,
                              "max_cosine_to_training": round(cos, 6), "in_training": bool(cos > 0.999)})
                continue
            fe_s += c.fe_s
            rom_s += c.rom_s
            cases.append({
                "name": f"{name} @ {frac:.0%} tip deflection",
                "set": set_name,
                "tip_deflection_frac_semispan": round(c.tip_deflection_frac, 5),
                "tip_twist_deg": round(float(np.degrees(c.fe.twist)), 4),
                "rel_error_deflection": float(c.rel_error[0]),
                "rel_error_twist": float(c.rel_error[1]),
                "rel_error_foreshortening": float(c.rel_error[2]),
                "max_cosine_to_training": round(cos, 6),
                "in_training": bool(cos > 0.999),
            })
    return cases, fe_s, rom_s


def worst_errors(cases: list[dict]) -> dict:
    """Per set, the largest relative error of each tip measure up to 30 % and at 40 %."""
    out = {}
    for set_name in ("validation", "test"):
        row = {}
        for label, sel in (("to_30pct", lambda c: c["tip_deflection_frac_semispan"] <= 0.35),
                           ("at_40pct", lambda c: c["tip_deflection_frac_semispan"] > 0.35)):
            chosen = [c for c in cases if c["set"] == set_name and sel(c)]
            failed = sum("rom_failure" in c for c in chosen)
            # worst over the cases the ROM solved; the ones it could not are counted apart
            row[label] = {k: max((c[f"rel_error_{k}"] for c in chosen if "rom_failure" not in c), default=None)
                          for k in ("deflection", "twist", "foreshortening")}
            row[label]["rom_failures"] = failed
        out[set_name] = row
    return out


def _refit_with(mesh: BeamMesh, fixed: np.ndarray, ident, settings: IdentificationSettings,
                loads: np.ndarray, copies: int = 1):
    """The ROM refitted on ``ident``'s training states plus ``copies`` copies of the FE states of
    ``loads`` (c, n_nodes, 6) at 9 levels each, every state kept (no envelope cut)."""
    wide = dataclasses.replace(settings, increments_per_case=9, envelope_twist=1.0,
                               envelope_deflection=10.0, envelope_chord=1.0)
    extra, _ = solve_training_states(mesh, fixed, loads, wide)
    d, rep = ident.data, (lambda a: np.concatenate([a] * copies))
    both = dataclasses.replace(
        d, displacement=np.vstack([d.displacement, rep(extra.displacement)]),
        nodal_load=np.vstack([d.nodal_load, rep(extra.nodal_load)]),
        load_factor=np.concatenate([d.load_factor, rep(extra.load_factor)]),
        case=np.concatenate([d.case] + [extra.case + d.case.max() + 1 + k * (extra.case.max() + 1)
                                        for k in range(copies)]),
        tip_deflection=np.concatenate([d.tip_deflection, rep(extra.tip_deflection)]))
    return fit_rom(mesh, fixed, both, settings)[0]


def oracle_worst(mesh: BeamMesh, fixed: np.ndarray, ident, held_out: dict, settings: IdentificationSettings,
                 fractions=(0.1, 0.2, 0.3, 0.4)) -> dict:
    """Worst held-out errors per set of the cubic refitted on the training states plus the FE
    states of every held-out load at 9 levels up to 45 % of the span (an in-sample fit: the best
    the basis and the cubic form carry, whatever the training loads)."""
    loads = np.array([scale_to_tip_deflection(mesh, fixed, f, 0.45) for _, f in held_out.values()])
    rom = _refit_with(mesh, fixed, ident, settings, loads)
    cases, _, _ = held_out_cases(mesh, fixed, rom, held_out, fractions, ident.case_loads)
    return worst_errors(cases)


def weighted_oracle(mesh: BeamMesh, fixed: np.ndarray, ident, held_out: dict, settings: IdentificationSettings,
                    case: str, weight: int, fractions=(0.1, 0.2, 0.3, 0.4)) -> dict:
    """The cubic refitted on the training states plus ``weight`` copies of the FE states of the
    one held-out load whose name contains ``case`` (9 levels up to 45 % of the span): whether
    the form in this basis can carry that case at all, and what it costs the others.  Returns
    {"case", "weight", "twist_error" (per fraction), "others_worst" (per set)}."""
    names = [k for k in held_out if case in k]
    if len(names) != 1:
        raise ValueError(f"--oracle-case {case!r} matches {len(names)} held-out loads: {sorted(held_out)}")
    load = scale_to_tip_deflection(mesh, fixed, held_out[names[0]][1], 0.45)
    rom = _refit_with(mesh, fixed, ident, settings, load[None], weight)
    cases, _, _ = held_out_cases(mesh, fixed, rom, held_out, fractions, ident.case_loads)
    mine = [c for c in cases if c["name"].startswith(names[0] + " @")]
    return {"case": names[0], "weight": int(weight),
            "twist_error": {f"{c['tip_deflection_frac_semispan']:.2f}": c["rel_error_twist"] for c in mine},
            "others_worst": worst_errors([c for c in cases if c not in mine])}


def seed_scatter(mesh: BeamMesh, fixed: np.ndarray, chord: np.ndarray, aero_load, settings: IdentificationSettings,
                 seeds, fractions=(0.1, 0.2, 0.3, 0.4)) -> dict:
    """Worst held-out errors per set of ROMs identified with other random training draws.

    The training loads are random (Eq. 7 weights, modal perturbations, tip loads); this shows how
    much the held-out accuracy depends on the draw, not only on the settings.
    """
    held_out = held_out_loads(mesh, chord)
    out = {}
    for seed in seeds:
        ident = identify_rom(mesh, fixed, aero_load, dataclasses.replace(settings, seed=int(seed)))
        cases, _, _ = held_out_cases(mesh, fixed, ident.rom, held_out, fractions, ident.case_loads)
        out[str(int(seed))] = worst_errors(cases)
    return out


def run_benchmark(mesh: BeamMesh, fixed: np.ndarray, chord: np.ndarray, aero_load=None,
                  settings: IdentificationSettings = IdentificationSettings(),
                  fractions=(0.1, 0.2, 0.3, 0.4)) -> dict:
    """Identify the ROM of ``mesh`` and compare it with the FE on held-out follower loads."""
    if aero_load is None:
        aero_load = _strip().strip_theory_load(mesh, chord)
    t0 = time.perf_counter()
    ident = identify_rom(mesh, fixed, aero_load, settings)
    identify_s = time.perf_counter() - t0
    rom = ident.rom
    held_out = held_out_loads(mesh, chord)
    cases, fe_s, rom_s = held_out_cases(mesh, fixed, rom, held_out, fractions, ident.case_loads)
    # without the spanwise modes (same FE states, refitted; the conservative ROM has none)
    no_span = None
    if not settings.conservative:
        rom0, *_ = fit_rom(mesh, fixed, ident.data, dataclasses.replace(settings, n_spanwise=0))
        f30 = scale_to_tip_deflection(mesh, fixed, held_out["elliptic lift + tip force"][1], 0.3)
        no_span = compare_static(mesh, fixed, rom0, f30)
    tangent = {}
    for frac in (0.3,):
        try:
            fe_f, rom_f = compare_tangent_frequencies(
                mesh, fixed, rom, scale_to_tip_deflection(mesh, fixed, held_out["elliptic lift + tip force"][1], frac))
        except RomNonConvergenceError as exc:
            tangent[f"{frac:.0%}"] = {"rom_failure": str(exc)}
            continue
        tangent[f"{frac:.0%}"] = {"fe_hz": fe_f.round(4).tolist(), "rom_hz": rom_f.round(4).tolist(),
                                  "rel_error": (rom_f / fe_f - 1).round(5).tolist()}
    r = ident.regression
    return {
        "cases": cases,
        "worst": worst_errors(cases),
        "identify_s": identify_s,
        "fe_solve_s": fe_s,
        "rom_solve_s": rom_s,
        "n_modes": rom.n_modes,
        "labels": list(rom.labels),
        "n_samples": r.n_samples,
        "n_unknowns_per_equation": r.n_unknowns,
        "fit_residual": r.relative_residual,
        "condition_number": r.condition_number,
        "force_tangent_us": _micro_benchmark(rom),
        "rom_fe_speed_ratio": fe_s / max(rom_s, 1e-12),
        "identification_timings": ident.timings,
        "conservative": settings.conservative,
        "without_spanwise_modes_30pct": None if no_span is None else {
            "rel_error_deflection": float(no_span.rel_error[0]),
            "rel_error_twist": float(no_span.rel_error[1]),
            "rel_error_foreshortening": float(no_span.rel_error[2]),
        },
        "tangent_frequencies": tangent,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the JSON summary only")
    ap.add_argument("--model", metavar="PATH", nargs="?", const="", default=None,
                    help="aircraft model TOML: benchmark its right wing (default: tapered test wing;"
                         " without PATH: the built-in flying wing)")
    ap.add_argument("--seeds", type=int, default=0, metavar="N",
                    help="also identify with the training draws seed 0..N-1 and report each one's"
                         " worst held-out errors per set (adds 'worst_by_seed' to the JSON)")
    ap.add_argument("--oracle", action="store_true",
                    help="also refit on the training plus the held-out states (adds 'oracle_worst')")
    ap.add_argument("--oracle-case", metavar="NAME",
                    help="refit with the FE states of the one held-out load whose name contains NAME "
                         "added --oracle-weight times (adds 'weighted_oracle')")
    ap.add_argument("--oracle-weight", type=int, default=100, metavar="K",
                    help="copies of that load's states (default 100)")
    ap.add_argument("--conservative", action="store_true",
                    help="identify the conservative (strain-energy) ROM, IdentificationSettings("
                         "conservative=True), instead of the regression of Eq. 6")
    ap.add_argument("--energy-form", choices=[f.value for f in EnergyForm], default=None,
                    help="with --conservative: the strain energy's form (IdentificationSettings."
                         "energy_form; default polynomial)")
    args = ap.parse_args(argv)
    if args.energy_form and not args.conservative:
        ap.error("--energy-form needs --conservative")
    if args.seeds < 0:
        ap.error(f"--seeds must be >= 0, got {args.seeds}")
    if args.oracle_weight < 1:
        ap.error(f"--oracle-weight must be >= 1, got {args.oracle_weight}")
    if args.model is None:
        mesh, fixed, chord = test_wing()
        aero_load = _strip().strip_theory_load(mesh, chord)
        wing = "tapered test wing (strip-theory test loads)"
    else:
        mesh, fixed, chord, aero_load = flying_wing(args.model or None)
        wing = f"right wing of {args.model or 'the built-in model'} (vortex-lattice test loads)"
    # the conservative ROM with the test loads and envelope its design was measured on
    settings = (conservative_settings(energy_form=EnergyForm(args.energy_form or "polynomial"))
                if args.conservative else IdentificationSettings())
    res = run_benchmark(mesh, fixed, chord, aero_load=aero_load, settings=settings)
    if args.oracle or args.oracle_case:
        ident = identify_rom(mesh, fixed, aero_load, settings)
    if args.oracle:
        res["oracle_worst"] = oracle_worst(mesh, fixed, ident, held_out_loads(mesh, chord), settings)
    if args.oracle_case:
        try:
            res["weighted_oracle"] = weighted_oracle(mesh, fixed, ident, held_out_loads(mesh, chord), settings,
                                                     args.oracle_case, args.oracle_weight)
        except ValueError as exc:
            ap.error(str(exc))
    if args.seeds:
        others = [s for s in range(args.seeds) if s != settings.seed]
        res["worst_by_seed"] = {str(settings.seed): res["worst"]} if settings.seed < args.seeds else {}
        res["worst_by_seed"].update(seed_scatter(mesh, fixed, chord, aero_load, settings, others))
    if args.json:
        keys = (("conservative", "cases", "worst", "identify_s", "identification_timings", "fit_residual",
                 "fe_solve_s", "rom_solve_s", "tangent_frequencies") + (("worst_by_seed",) if args.seeds else ())
                + (("oracle_worst",) if args.oracle else ())
                + (("weighted_oracle",) if args.oracle_case else ()))
        print(json.dumps({k: res[k] for k in keys}, indent=1))
        return 0
    kind = "conservative (strain-energy)" if res["conservative"] else "regression (Eq. 6)"
    print(f"ROM vs nonlinear FE: {wing}, {mesh.n_elements} elements, {res['n_modes']} ROM coordinates, {kind}")
    print(f"  basis: {' '.join(res['labels'])}")
    print(f"  identification {res['identify_s']:.2f} s: {res['n_samples']} samples, "
          f"{res['n_unknowns_per_equation']} unknowns per equation, fit residual "
          f"{res['fit_residual']:.2e}, condition number {res['condition_number']:.2e}")
    print("  held-out follower load cases (relative errors, %):")
    print(f"    {'case':78s} {'set':>10s} {'tip/L':>6s} {'twist':>7s} {'defl':>6s} {'twist':>6s} {'fore':>6s}")
    for c in res["cases"]:
        if "rom_failure" in c:
            print(f"    {c['name']:78s} {c['set']:>10s}  ROM failed: {c['rom_failure'][:60]}")
            continue
        print(f"    {c['name']:78s} {c['set']:>10s} {c['tip_deflection_frac_semispan']:6.3f} {c['tip_twist_deg']:6.2f}d"
              f" {100 * c['rel_error_deflection']:6.2f} {100 * c['rel_error_twist']:6.2f}"
              f" {100 * c['rel_error_foreshortening']:6.2f}")
    ns = res["without_spanwise_modes_30pct"]
    if ns is not None:
        print(f"  without the spanwise modes, 30 %: deflection {100 * ns['rel_error_deflection']:.2f} %,"
              f" twist {100 * ns['rel_error_twist']:.2f} %, foreshortening {100 * ns['rel_error_foreshortening']:.1f} %")
    for k, v in res["tangent_frequencies"].items():
        if "rom_failure" in v:
            print(f"  tangent frequencies about the {k} state: ROM failed: {v['rom_failure'][:60]}")
            continue
        print(f"  tangent frequencies about the {k} state, FE  [Hz]: {v['fe_hz']}")
        print(f"                                      ROM error [%]: {np.round(100 * np.array(v['rel_error']), 2).tolist()}")
    for seed, sets in res.get("worst_by_seed", {"(this run)": res["worst"]}).items():
        for set_name, row in sets.items():
            cell = lambda r: ("/".join(f"{100 * r[k]:.2f}" for k in ("deflection", "twist", "foreshortening"))  # noqa: E731
                              + " %" + (f" (+{r['rom_failures']} cases the ROM could not solve)"
                                        if r["rom_failures"] else ""))
            print(f"  seed {seed} {set_name:10s}: worst error to 30 % (defl/twist/fore) "
                  f"{cell(row['to_30pct'])}, at 40 % {cell(row['at_40pct'])}")
    for set_name, row in res.get("oracle_worst", {}).items():
        print(f"  oracle fit (training + held-out states) {set_name:10s}: worst to 30 % {cell(row['to_30pct'])},"
              f" at 40 % {cell(row['at_40pct'])}")
    if "weighted_oracle" in res:
        w = res["weighted_oracle"]
        print(f"  oracle fit with {w['weight']} copies of '{w['case']}': its twist error "
              + ", ".join(f"{100 * v:.2f} % at {k}" for k, v in w["twist_error"].items() if v is not None))
        for set_name, row in w["others_worst"].items():
            print(f"    the other cases, {set_name:10s}: worst to 30 % {cell(row['to_30pct'])}, at 40 % {cell(row['at_40pct'])}")
    print(f"  force + tangent evaluation: {res['force_tangent_us']:.1f} us")
    print(f"  static solves: FE {res['fe_solve_s']:.2f} s, ROM {res['rom_solve_s']:.3f} s "
          f"(ROM {res['rom_fe_speed_ratio']:.0f}x faster)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
