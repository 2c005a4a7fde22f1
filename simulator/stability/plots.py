"""PNG figures of a stability study: the seed paper's root loci (Figs. 2-5), V-g and V-f
diagrams, and the trim curves.

* ``root_locus_<case>.png``: per case, each structural branch's roots (real part [1/s] against
  imaginary part / 2 pi [Hz]) over the sweep, one colour per branch, the lowest speed an open
  circle and the highest a filled triangle, the critical crossing a star labelled with its speed;
* ``vg_vf_<case>.png``: per case, damping ratio and frequency of each branch against speed;
* ``trim.png``: angle of attack and elevon [deg], thrust [N] and tip deflection / semispan
  against speed, for each trim the study ran (linear CMS, nonlinear ROM);
* ``preload.png`` (:func:`write_preload_plots`): a cantilever's flutter speed and frequency
  against its tip deflection / semispan under the dead tip forces of a preload study.

Figures are drawn with matplotlib's Agg backend (no display) and written atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from simulator.flight.trim import TrimVariant  # noqa: E402
from simulator.archive import atomic_write  # noqa: E402

from .analysis import StabilityResult  # noqa: E402
from .cases import Case, critical_crossing  # noqa: E402
from .study import StudyResult, root_locus, trim_curves, vg_data  # noqa: E402

__all__ = ["root_locus_figure", "vg_vf_figure", "trim_figure", "preload_figure", "write_plots",
           "write_preload_plots"]

_TITLES = {Case.LINEAR_ELASTIC: "linear, elastic only", Case.NONLINEAR_ELASTIC: "nonlinear, elastic only",
           Case.LINEAR_INTEGRATED: "linear, rigid body + elastic",
           Case.NONLINEAR_INTEGRATED: "nonlinear, rigid body + elastic"}
_TRIM_LABELS = {TrimVariant.LINEAR_CMS: "linear CMS", TrimVariant.NONLINEAR_ROM: "nonlinear ROM"}
DPI = 110


def _colours(names) -> dict[str, tuple]:
    """One colour per branch name, in order of appearance."""
    cmap = plt.get_cmap("tab10" if len(names) <= 10 else "tab20")
    return {n: cmap(i % cmap.N) for i, n in enumerate(dict.fromkeys(names))}


def _critical_label(result: StabilityResult) -> tuple[object, str] | tuple[None, str]:
    c = critical_crossing(result)
    if c is None:
        return None, "no crossing in the sweep"
    return c, f"{c.kind.value} {c.velocity:.2f} m/s, {c.frequency / (2 * np.pi):.2f} Hz ({result.names[c.branch]})"


def root_locus_figure(result: StabilityResult, case: Case) -> Figure:
    """The root locus of one case (module docstring)."""
    data = root_locus(result)
    speeds = data["speeds_m_s"]
    colours = _colours([b["name"] for b in data["branches"]])
    fig, ax = plt.subplots(figsize=(7.5, 5.5), layout="constrained")
    for b in data["branches"]:
        re, f = np.asarray(b["real"]), np.asarray(b["imag"]) / (2 * np.pi)
        colour = colours[b["name"]]
        ax.plot(re, f, "-", color=colour, lw=1.2, marker=".", ms=3, label=b["name"])
        ax.plot(re[0], f[0], "o", mfc="none", mec=colour, ms=6)
        ax.plot(re[-1], f[-1], "^", color=colour, ms=6)
    c, label = _critical_label(result)
    if c is not None:
        ax.plot(c.eigenvalue.real, abs(c.eigenvalue.imag) / (2 * np.pi), "*", color="k", ms=14, zorder=5,
                label=label)
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part / 2\u03c0 [Hz]")
    ax.set_title(f"root locus, {_TITLES[case]}: {speeds[0]:.0f} m/s (\u25cb) to {speeds[-1]:.0f} m/s (\u25b2)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="best")
    return fig


def vg_vf_figure(result: StabilityResult, case: Case) -> Figure:
    """Damping ratio (V-g) and frequency (V-f) of each branch against speed."""
    data = vg_data(result)
    v = np.asarray(data["speeds_m_s"])
    colours = _colours([b["name"] for b in data["branches"]])
    fig, (ag, af) = plt.subplots(2, 1, figsize=(7.5, 7.0), sharex=True, layout="constrained")
    for b in data["branches"]:
        colour = colours[b["name"]]
        ag.plot(v, b["damping_ratio"], "-", color=colour, lw=1.2, label=b["name"])
        af.plot(v, b["frequency_hz"], "-", color=colour, lw=1.2)
    c, label = _critical_label(result)
    if c is not None:
        for ax in (ag, af):
            ax.axvline(c.velocity, color="k", ls="--", lw=0.8)
        ag.plot(c.velocity, 0.0, "*", color="k", ms=12, label=label)
    ag.axhline(0.0, color="0.4", lw=0.8)
    ag.set_ylabel("damping ratio  -Re \u03bb / |\u03bb|")
    af.set_ylabel("frequency [Hz]")
    af.set_xlabel("speed [m/s]")
    ag.set_title(f"V-g and V-f, {_TITLES[case]}")
    for ax in (ag, af):
        ax.grid(True, lw=0.3)
    ag.legend(fontsize=7, loc="best")
    return fig


def trim_figure(study: StudyResult) -> Figure | None:
    """Angle of attack, elevon, thrust and tip deflection against speed for each trim the
    study ran; None when it ran none (the linear elastic case alone needs no trim)."""
    variants = [v for v in _TRIM_LABELS if v in study.trims]
    if not variants:
        return None
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.5), sharex=True, layout="constrained")
    panels = (("alpha_deg", "angle of attack [deg]"), ("elevon_deg", "elevon [deg]"),
              ("thrust_N", "thrust [N]"), ("tip_deflection_frac_semispan", "tip deflection / semispan"))
    for variant in variants:
        rows = trim_curves(study, variant)
        v = [row["speed_m_s"] for row in rows]
        for ax, (key, _) in zip(axes.flat, panels):
            ax.plot(v, [row[key] for row in rows], "-o", ms=3, lw=1.2, label=_TRIM_LABELS[variant])
    for ax, (_, label) in zip(axes.flat, panels):
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    for ax in axes[1]:
        ax.set_xlabel("speed [m/s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"1 g level-flight trim, altitude {study.settings.altitude:.0f} m")
    return fig


def preload_figure(points) -> Figure:
    """Flutter speed [m/s] and frequency [Hz] against tip deflection / semispan, one point per
    tip force of a preload study (:class:`~simulator.stability.preload.PreloadPoint`), in order
    of deflection; forces without a crossing in the sweep are left out and counted in the title."""
    rows = sorted((p.deflection_ratio, p.flutter_speed, p.flutter_frequency) for p in points
                  if p.flutter_speed is not None)
    fig, (av, af) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True, layout="constrained")
    if rows:
        d, v, f = (np.asarray(c, dtype=float) for c in zip(*rows))
        av.plot(d, v, "-o", color="C0", ms=5, lw=1.4)
        af.plot(d, f, "-s", color="C3", ms=5, lw=1.4)
    av.set_ylabel("flutter speed [m/s]")
    af.set_ylabel("flutter frequency [Hz]")
    af.set_xlabel("tip deflection / semispan")
    missing = len(points) - len(rows)
    av.set_title("flutter about the preloaded state (dead tip force)"
                 + (f"; {missing} force(s) without flutter in the sweep" if missing else ""))
    for ax in (av, af):
        ax.grid(True, lw=0.3)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=DPI)
    finally:
        plt.close(fig)
    data = buffer.getvalue()
    return atomic_write(path, lambda f: f.write(data))


def write_plots(study: StudyResult, directory: str | Path) -> list[Path]:
    """Every figure of the study (module docstring) as PNG in ``directory`` (an existing
    folder); returns the paths written."""
    directory = Path(directory)
    out = []
    for case, result in study.results.items():
        out.append(_save(root_locus_figure(result, case), directory / f"root_locus_{case.value}.png"))
        out.append(_save(vg_vf_figure(result, case), directory / f"vg_vf_{case.value}.png"))
    fig = trim_figure(study)
    if fig is not None:
        out.append(_save(fig, directory / "trim.png"))
    return out


def write_preload_plots(points, directory: str | Path) -> list[Path]:
    """``preload.png`` of a preload study's points in ``directory`` (an existing folder)."""
    return [_save(preload_figure(points), Path(directory) / "preload.png")]
