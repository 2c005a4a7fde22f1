"""Steady air loads on the deformed aircraft: milliseconds per ``air_loads`` call, same run.

Model: the built-in flying wing, default lattice density (20 boxes per metre of span x 8
chordwise: 768 boxes), stick model of 89 nodes, alpha = 4 deg, q = 250 Pa, Mach 0.  Two
deformed states: the wing bent up (tip rise 0.3 m) and twisted nose down, symmetric (trim, the
ROM identification's test loads), and the same with the right wing bent 20 % more
(asymmetric).

* ``air_loads``: :func:`simulator.aero.air_loads.air_loads` as used by trim and the ROM
  identification: blocked normal-component vortex-lattice build, LU solve of the one
  right-hand side (a symmetric lattice as two half-size systems, half of D built), sparse
  spline transpose, undeformed box grids reused.
* reference: the steps of the previous implementation in this same run: full Biot-Savart
  velocity vectors for all pairs at once (:func:`simulator.aero.vlm.horseshoe_velocity`),
  explicit inverse of D, dense (n_box, 3, 6 n_nodes) spline matrix contracted with the box
  forces.  (The previous code also built two more dense spline matrices and scattered all
  three into the global DOF numbering, so its real time was higher: 247 ms per call measured
  on the development machine at commit 48babcc against 20 ms (symmetric) and 40 ms
  (asymmetric) after, one BLAS thread.)

``--json`` prints one JSON object ``{"boxes", "nodes", "repeats", "symmetric_ms",
"asymmetric_ms", "reference_ms", "speedup_symmetric", "speedup_asymmetric", "max_rel_diff"}``
(times in milliseconds per call, max_rel_diff the largest difference of the nodal loads to the
reference relative to their largest entry, over both states).
BLAS runs single-threaded unless OPENBLAS_NUM_THREADS is set.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import sys
import time

import numpy as np

from simulator.aero import vlm
from simulator.aero.air_loads import SteadyAeroModel, air_loads, steady_aero_model
from simulator.aero.planform import deform_lattice
from simulator.aero.spline import beam_spline, box_forces
from simulator.model.toml_io import load_model
from simulator.structure.rotation import exp_so3
from simulator.structure.stick_model import build_stick_model

ALPHA = np.radians(4.0)
Q = 250.0


def reference_air_loads(aero: SteadyAeroModel, nodes, u, rot, alpha, q) -> np.ndarray:
    """The previous implementation's steps (slow path, for the comparison only)."""
    line = aero.polyline
    lat = deform_lattice(aero.planforms, nodes[line], u[line], rot[line])
    w = vlm.freestream_downwash(lat, alpha, incidence=aero.incidence)
    d = vlm._normalwash_reference(lat.collocation, lat.normal, lat.doublet_left,
                                  lat.doublet_right, lat.chord, aero.mach)
    dcp = -np.linalg.inv(d) @ w
    spline = beam_spline(lat, (nodes + u)[line], node_ids=line, n_nodes=aero.n_nodes)
    return np.einsum("ikd,ik->d", spline.load, box_forces(lat, dcp, q)).reshape(-1, 6)


def _states(nodes):
    y = nodes[:, 1]
    s = np.clip((np.abs(y) - 0.3) / 2.1, 0.0, None)
    theta = np.zeros_like(nodes)
    theta[:, 0] = np.sign(y) * 0.6 * s
    theta[:, 1] = -0.03 * s
    rot = exp_so3(theta)
    sym = np.zeros_like(nodes)
    sym[:, 2] = 0.3 * s ** 2
    asym = sym * (1.0 + 0.2 * (y > 0.0))[:, None]
    return {"symmetric": (sym, rot), "asymmetric": (asym, rot)}


def _ms(fn, repeats: int) -> tuple[float, np.ndarray]:
    out = fn()                                   # warm-up (and the result)
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    return 1e3 * (time.perf_counter() - t0) / repeats, out


def run(repeats: int = 10, reference_repeats: int = 3) -> dict:
    model = load_model()
    stick = build_stick_model(model)
    aero = steady_aero_model(model, stick)
    nodes = stick.mesh.nodes
    res = {"boxes": int(sum(g.control_surface.size for g in aero.grids)),
           "nodes": int(stick.mesh.n_nodes), "repeats": repeats}
    max_rel = 0.0
    for name, (u, rot) in _states(nodes).items():
        t_new, f_new = _ms(lambda: air_loads(aero, nodes, u, rot, ALPHA, Q), repeats)
        res[f"{name}_ms"] = round(t_new, 2)
        if name == "symmetric":
            t_ref, f_ref = _ms(lambda: reference_air_loads(aero, nodes, u, rot, ALPHA, Q),
                               reference_repeats)
            res["reference_ms"] = round(t_ref, 2)
        else:
            f_ref = reference_air_loads(aero, nodes, u, rot, ALPHA, Q)
        max_rel = max(max_rel, float(np.max(np.abs(f_new - f_ref)) / np.max(np.abs(f_ref))))
    res["speedup_symmetric"] = round(res["reference_ms"] / res["symmetric_ms"], 1)
    res["speedup_asymmetric"] = round(res["reference_ms"] / res["asymmetric_ms"], 1)
    res["max_rel_diff"] = max_rel
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=10, help="timed calls per state")
    args = ap.parse_args(argv)
    res = run(args.repeats)
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"air_loads, built-in flying wing: {res['boxes']} boxes, {res['nodes']} beam nodes, "
          f"alpha 4 deg, q {Q:.0f} Pa")
    print(f"air_loads, symmetric state   : {res['symmetric_ms']:8.1f} ms per call")
    print(f"air_loads, asymmetric state  : {res['asymmetric_ms']:8.1f} ms per call")
    print(f"reference (previous steps)   : {res['reference_ms']:8.1f} ms per call")
    print(f"speed-up symmetric/asymmetric: {res['speedup_symmetric']:.1f} x / "
          f"{res['speedup_asymmetric']:.1f} x")
    print(f"max relative difference      : {res['max_rel_diff']:.1e} (nodal loads vs reference)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
