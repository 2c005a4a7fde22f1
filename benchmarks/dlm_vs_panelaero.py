"""Doublet lattice: flexwing vs DLR PanelAero (quartic), 640-box flat wing, same run.

Lattice: rectangular flat wing with the reference flying wing's span and mean chord
(4.80 m, 0.2802 m = 1.345 m^2 / 4.80 m), 80 spanwise x 8 chordwise boxes over the full span.
Both codes build the full 640 x 640 downwash-to-pressure matrix Qjj (dcp = Qjj w) at each
reduced frequency, at Mach 0.0 and 0.5:

* PanelAero: ``VLM.calc_Ajj`` once per Mach number (as its ``DLM.calc_Qjjs`` does), then per
  frequency ``DLM.calc_Ajj(..., method='quartic')`` and ``-inv``.  (``calc_Qjjs`` of PanelAero
  2025.8 hard-wires the parabolic kernel; this loop is its quartic equivalent.)
* flexwing: :func:`simulator.aero.dlm.prepare_doublet_lattice` once per Mach number (the set-up
  is inside the timing), then :func:`simulator.aero.dlm.downwash_to_pressure` per frequency.

Reduced frequencies: PanelAero's k = omega/U [1/m] = 0, 0.05, 0.1, 0.2, 0.5, 1.0; flexwing is
called with Nastran's k = omega c_ref / (2U) = k_PanelAero * c_ref / 2 (c_ref = 0.2802 m).

``--json`` prints one JSON object
``{"panels", "k_values", "machs", "flexwing_s", "panelaero_s", "speedup", "max_rel_diff"}``
with k_values in PanelAero's omega/U [1/m], times in seconds summed over both Mach numbers and
all six frequencies, max_rel_diff the largest relative Frobenius difference of Qjj.
``--no-mirror`` disables flexwing's use of the lattice's y = 0 mirror symmetry (the general
path); the default uses it, as flexwing does for every mirror-symmetric lattice.
BLAS runs single-threaded for both codes unless OPENBLAS_NUM_THREADS is set.
"""

from __future__ import annotations

import os

# One BLAS thread for both codes (set before numpy loads): on a shared 2-core machine the
# threaded inversions of both codes otherwise spin against other work.  Override by setting
# OPENBLAS_NUM_THREADS yourself.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import copy
import json
import logging
import sys
import time

import numpy as np

from simulator.aero import dlm
from simulator.aero.lattice import panelaero_aerogrid
from simulator.aero.options import KernelMethod
from simulator.aero.planform import build_lattice, rectangular_wing

SPAN = 4.80
C_REF = 1.345 / 4.80
K_PANELAERO = [0.0, 0.05, 0.1, 0.2, 0.5, 1.0]
MACHS = [0.0, 0.5]


def run(n_span: int = 80, n_chord: int = 8, machs=MACHS, k_values=K_PANELAERO,
        use_mirror: bool = True) -> dict:
    from panelaero import DLM, VLM

    logging.getLogger().setLevel(logging.ERROR)
    lattice = build_lattice(rectangular_wing(SPAN, C_REF, n_span, n_chord))
    grid = panelaero_aerogrid(lattice)
    n = lattice.n

    t_fw = 0.0
    t_pa = 0.0
    max_rel = 0.0
    for mach in machs:
        # flexwing
        t0 = time.perf_counter()
        prep = dlm.prepare_doublet_lattice(lattice, mach, use_mirror=use_mirror)
        q_fw = [dlm.downwash_to_pressure(prep, k * C_REF / 2.0, C_REF) for k in k_values]
        t_fw += time.perf_counter() - t0
        del prep
        # PanelAero (quartic), same frequencies
        t0 = time.perf_counter()
        a_vlm, _ = VLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach)
        q_pa = []
        for k in k_values:
            if k == 0.0:
                a = a_vlm
            else:
                a = a_vlm + DLM.calc_Ajj(aerogrid=copy.deepcopy(grid), Ma=mach, k=k,
                                         method=KernelMethod.QUARTIC.value)
            q_pa.append(-np.linalg.inv(a))
        t_pa += time.perf_counter() - t0
        for a, b in zip(q_fw, q_pa):
            max_rel = max(max_rel, float(np.linalg.norm(a - b) / np.linalg.norm(b)))
    return {
        "panels": int(n),
        "k_values": list(map(float, k_values)),
        "machs": list(map(float, machs)),
        "flexwing_s": round(t_fw, 4),
        "panelaero_s": round(t_pa, 4),
        "speedup": round(t_pa / t_fw, 2),
        "max_rel_diff": max_rel,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--no-mirror", action="store_true",
                    help="do not exploit the lattice's mirror symmetry in flexwing")
    ap.add_argument("--n-span", type=int, default=80)
    ap.add_argument("--n-chord", type=int, default=8)
    args = ap.parse_args(argv)
    res = run(args.n_span, args.n_chord, use_mirror=not args.no_mirror)
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"Doublet lattice, flat rectangular wing {SPAN} m x {C_REF:.4f} m, "
          f"{res['panels']} boxes ({args.n_span} spanwise x {args.n_chord} chordwise)")
    print(f"Mach numbers        : {res['machs']}")
    print(f"k = omega/U [1/m]   : {res['k_values']}  (flexwing k = omega c/2U = that x "
          f"{C_REF / 2:.4f})")
    print(f"mirror symmetry used: {not args.no_mirror}")
    print(f"flexwing  (set-up + {len(res['k_values'])} Qjj per Mach): {res['flexwing_s']:.3f} s")
    print(f"PanelAero (quartic, same work)         : {res['panelaero_s']:.3f} s")
    print(f"speed-up                               : {res['speedup']:.2f} x")
    print(f"max relative Frobenius difference Qjj  : {res['max_rel_diff']:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
