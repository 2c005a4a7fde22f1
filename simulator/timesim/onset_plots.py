"""PNG figure of the motion above the body-freedom-flutter onset: ``above_onset_<case>.png``,
the identified output against time at the window's upper speed with the envelope's peaks and
the classification (divergence / limit cycle) in the title; a logarithmic axis for a
divergence.  Agg backend, written atomically (:mod:`simulator.stability.plots`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from simulator.stability.plots import _save  # noqa: E402

from .model import OUTPUT_UNITS  # noqa: E402
from .onset import CaseOnset  # noqa: E402

__all__ = ["above_onset_figure", "write_onset_plots"]


def above_onset_figure(onset: CaseOnset, output: str = "pitch_rate"):
    """The figure of one case's run above the onset."""
    fig, (ax, ax_log) = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    r, env = onset.above_response, onset.above
    unit = OUTPUT_UNITS.get(output, "1")
    ax.plot(r.time, r.values, lw=0.7, label=output)
    ax.plot(env.peak_times, env.peaks, "k.", ms=3, label="envelope (peaks of |y|)")
    ax.set_ylabel(f"{output} [{unit}]")
    ax.legend(loc="upper left", fontsize=8)
    ax_log.semilogy(env.peak_times, env.peaks, "k.-", ms=3, lw=0.5)
    ax_log.set_xlabel("time [s]")
    ax_log.set_ylabel(f"envelope [{unit}] (log)")
    detail = (f"amplitude {env.amplitude:.3g} {unit}" if env.kind == "limit cycle"
              else f"envelope growth {env.growth_first:.3g} -> {env.growth_last:.3g} 1/s")
    fig.suptitle(f"{onset.case.value}: {onset.above_speed:.2f} m/s ({onset.above_speed / onset.time_domain_speed:.2f} "
                 f"x onset {onset.time_domain_speed:.2f} m/s): {env.kind}, {detail}", fontsize=9)
    for a in (ax, ax_log):
        a.grid(True, lw=0.3)
    return fig


def write_onset_plots(onsets, directory: str | Path, output: str = "pitch_rate") -> list[Path]:
    """``above_onset_<case>.png`` per case of ``onsets`` (case -> CaseOnset) into ``directory``."""
    directory = Path(directory)
    return [_save(above_onset_figure(o, output), directory / f"above_onset_{c.value}.png")
            for c, o in onsets.items() if o.above_response.time.size]
