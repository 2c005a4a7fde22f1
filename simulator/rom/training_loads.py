"""Test loads of the wing ROM identification (follower loads, one case per ray of q-space).

* :func:`generate_load_cases`: the cases of ``IdentificationSettings.load_family``, generic
  (:func:`generic_load_cases`, the default) or the seed paper's Eq. 7 (:func:`aero_load_cases`).
* :func:`tip_attachment_loads`, :func:`static_correction_loads`: loads whose static responses are
  the static correction vectors of the basis.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from simulator.structure.assembly import stiffness_matrix
from simulator.structure.mesh import BeamMesh

from .basis import RomBasis, node_frames
from .polynomial import n_cubic, n_quadratic
from .response import WingAxes, wing_axes
from .settings import AeroLoad, Coupling, IdentificationSettings, LoadFamily, StaticCorrectionSource


def _mode_tip_scale(axes: WingAxes, shape: np.ndarray, kind: str) -> float:
    """Tip flap/chord deflection [m] or twist [rad] of a mode shape (n_dof,)."""
    tip = shape.reshape(-1, 6)[axes.tip]
    s0, c0, n0 = axes.frame
    if kind == "torsion":
        return float(tip[3:] @ s0)
    if kind == "chord":
        return float(tip[:3] @ c0)
    if kind == "axial":
        return float(tip[:3] @ s0)
    return float(tip[:3] @ n0)



def generate_load_cases(
    mesh: BeamMesh,
    fixed: np.ndarray,
    aero_load: AeroLoad,
    settings: IdentificationSettings,
    linear: RomBasis,
    M: np.ndarray,
) -> np.ndarray:
    """Follower test loads (c, n_nodes, 6) of the identification, of ``settings.load_family``.

    linear : the linear-mode part of the basis (no spanwise modes); M : (n_dof, n_dof) mass.
    """
    n_cases = number_of_cases(linear, settings)
    if settings.load_family is LoadFamily.AERO:
        return aero_load_cases(mesh, fixed, aero_load, settings, linear, M, n_cases)
    return generic_load_cases(mesh, fixed, settings, n_cases)


def number_of_cases(linear: RomBasis, settings: IdentificationSettings) -> int:
    """Load cases (rays) of the identification.

    The levels of one case lie (nearly) on one ray in q-space, and a ray only fixes the values of
    the quadratic and the cubic form along it: the cubic needs as many rays as cubic monomials
    (and unknowns / levels at least), times ``sample_margin``."""
    n_static = sum(lab.startswith("static") for lab in linear.labels)
    n_fit = (linear.n - (n_static if settings.static_coupling is not Coupling.FULL else 0)
             + (settings.n_spanwise if settings.spanwise_coupling is Coupling.FULL else 0))
    unknowns = n_quadratic(n_fit) + n_cubic(n_fit)
    n_inc = max(1, settings.increments_per_case)
    return int(math.ceil(settings.sample_margin * max(unknowns / n_inc, n_cubic(n_fit))))


def _targets_and_signs(rng: np.random.Generator, n_cases: int, settings: IdentificationSettings):
    """Linear tip deflections / semispan spread over [min, max]_tip_deflection in random order,
    and the case signs (a share ``negative_fraction`` reversed)."""
    targets = np.linspace(settings.min_tip_deflection, settings.max_tip_deflection, n_cases)
    rng.shuffle(targets)
    signs = np.ones(n_cases)
    signs[rng.permutation(n_cases)[: int(round(settings.negative_fraction * n_cases))]] = -1.0
    return targets, signs


def generic_load_cases(mesh: BeamMesh, fixed: np.ndarray, settings: IdentificationSettings,
                       n_cases: int) -> np.ndarray:
    """Generic follower test loads (n_cases, n_nodes, 6), independent of the aerodynamic model.

    Each case is drawn from the load families a wing carries, every term with its own random
    weight and sign:

    * a distributed lift along the local flap normal, of spanwise shape sum_k a_k B_k(eta) with
      the cubic Bernstein polynomials B_k of eta = s / semispan and a_k uniform in [0, 1] (this
      spans inboard, uniform, linear, elliptic-like and outboard loadings);
    * a distributed pitching moment about the local span axis, lift x (b0 + b1 eta), sized so that
      its linear tip twist is up to ``generic_twist_ratio`` x (the lift's linear tip deflection /
      semispan), nose up or nose down;
    * for half of the cases, a distributed chordwise force lift x (1 + c1 eta) of up to
      ``generic_chord_ratio`` x the lift, forward or aft;
    * for a share ``generic_point_fraction``, a point load at a random station between 20 % of the
      span and the tip: a flap force of -0.2..0.3 x the lift, a chord force of up to
      ``generic_chord_ratio`` x the lift and a torque of up to half the distributed moment's twist.

    The case is then scaled to a linear tip deflection between ``min_tip_deflection`` and
    ``max_tip_deflection`` of the semispan, a share ``negative_fraction`` reversed, and a share
    ``tip_load_fraction`` gets the random tip loads of :func:`_tip_test_loads` on top.  Why not the
    Eq. 7 loads alone: their moment and twist follow the lift of the shape, so a torsionally soft
    wing's nose-down twisted states, and chordwise and point loads, lie outside them
    (docs/rom_training.md).
    """
    rng = np.random.default_rng([settings.seed, 7])
    axes = wing_axes(mesh, fixed)
    L = axes.semispan
    lin_resp = _linear_tip_influence(mesh, fixed, axes)
    frames = node_frames(mesh)  # rows: span, chord, flap
    s = np.linalg.norm(mesh.nodes - mesh.nodes[axes.root], axis=1)
    eta = s / s.max()
    order = np.argsort(s)
    width = np.zeros(mesh.n_nodes)  # tributary length of each node along the span
    width[order] = np.gradient(s[order]) if mesh.n_nodes > 1 else 1.0
    clamped = np.unique(np.asarray(fixed, int) // 6)
    width[clamped] = 0.0
    bernstein = np.array([math.comb(3, k) * eta**k * (1 - eta) ** (3 - k) for k in range(4)])
    targets, signs = _targets_and_signs(rng, n_cases, settings)
    out = np.zeros((n_cases, mesh.n_nodes, 6))
    for c in range(n_cases):
        lift = width * (rng.uniform(0.0, 1.0, 4) @ bernstein)
        lift /= lift.sum()
        f = np.zeros((mesh.n_nodes, 6))
        f[:, :3] = lift[:, None] * frames[:, 2]
        twist_scale = settings.generic_twist_ratio * abs(lin_resp(f)[0]) / L
        m = np.zeros((mesh.n_nodes, 6))
        m[:, 3:] = (lift * (rng.uniform(-1, 1) + rng.uniform(-1, 1) * eta))[:, None] * frames[:, 0]
        m[clamped] = 0.0
        if abs(lin_resp(m)[2]) > 0:
            f += m * rng.uniform(-1, 1) * twist_scale / abs(lin_resp(m)[2])
        if rng.uniform() < 0.5:
            fc = np.zeros((mesh.n_nodes, 6))
            fc[:, :3] = (lift * (1 + rng.uniform(-1, 1) * eta))[:, None] * frames[:, 1]
            fc[clamped] = 0.0
            f += fc * rng.uniform(-1, 1) * settings.generic_chord_ratio / np.abs(fc[:, :3]).sum()
        if rng.uniform() < settings.generic_point_fraction:
            k = int(np.argmin(np.abs(eta - rng.uniform(0.2, 1.0))))
            u = rng.uniform(-1, 1, 3)
            f[k, :3] += (0.25 * u[0] + 0.05) * frames[k, 2] + settings.generic_chord_ratio * u[1] * frames[k, 1]
            t = np.zeros((mesh.n_nodes, 6))
            t[k, 3:] = frames[k, 0]
            f += t * u[2] * 0.5 * twist_scale / abs(lin_resp(t)[2])
        f[clamped] = 0.0
        out[c] = f * (signs[c] * targets[c] * L / abs(lin_resp(f)[0]))
    if settings.tip_load_fraction > 0:
        out += _tip_test_loads(mesh, fixed, out, settings, lin_resp)
    return out


def aero_load_cases(mesh: BeamMesh, fixed: np.ndarray, aero_load: AeroLoad,
                    settings: IdentificationSettings, linear: RomBasis, M: np.ndarray,
                    n_cases: int) -> np.ndarray:
    """The seed paper's test loads (n_cases, n_nodes, 6): Eq. 7 plus modal perturbations (steps 2
    of :mod:`simulator.rom.identify`)."""
    rng = np.random.default_rng(settings.seed)
    axes = wing_axes(mesh, fixed)
    L = axes.semispan
    kinds = np.array(linear.kinds)
    # the Eq. 7 load shapes combine the linear modes only; static corrections get perturbations
    is_mode = np.array([not lab.startswith("static") for lab in linear.labels])
    flap = [i for i, k in enumerate(kinds) if k == "flap" and is_mode[i]]
    bend = [i for i, k in enumerate(kinds) if k in ("flap", "chord") and is_mode[i]]
    tors = [i for i, k in enumerate(kinds) if k == "torsion" and is_mode[i]]
    unit = np.array([_mode_tip_scale(axes, linear.shapes[:, i], k) for i, k in enumerate(kinds)])
    unit[np.abs(unit) < 1e-12] = 1.0
    omega2 = np.diag(linear.stiffness)
    n_nodes = mesh.n_nodes
    clamped = np.unique(fixed // 6)
    lin_resp = _linear_tip_influence(mesh, fixed, axes)
    lin_tip = lambda f: lin_resp(f)[0]  # noqa: E731
    targets, signs = _targets_and_signs(rng, n_cases, settings)
    perturbed = np.zeros(n_cases, bool)
    perturbed[rng.permutation(n_cases)[: int(round(settings.perturbed_fraction * n_cases))]] = True
    aero_cases = np.zeros((n_cases, n_nodes, 6))
    for c in range(n_cases):
        # Eq. 7: the aerodynamic load of sum a_i phi_bend,i + sum a_j phi_tors,j
        a = np.zeros(linear.n)
        for i in bend:
            lim = settings.shape_bending_tip * L * (1.0 if i == flap[0] else 0.15)
            a[i] = rng.uniform(0.0 if i == flap[0] else -lim, lim) / unit[i]
        for r, i in enumerate(tors):
            lim = settings.shape_twist / (r + 1)
            a[i] = rng.uniform(-lim, lim) / unit[i]
        f = np.asarray(aero_load((linear.shapes @ a).reshape(n_nodes, 6)), float).reshape(n_nodes, 6)
        f[clamped] = 0.0
        d_lin = lin_tip(f)
        if abs(d_lin) < 1e-9 * L:
            raise ValueError("aero_load gives no tip deflection for a load shape")
        aero_cases[c] = f * (signs[c] * targets[c] * L / abs(d_lin))
    if settings.tip_load_fraction > 0:
        aero_cases += _tip_test_loads(mesh, fixed, aero_cases, settings, lin_resp)
    # modal perturbations: amplitude of each mode's linear response = perturbation_scale x its
    # RMS response to the aero cases, but at least the floor perturbation_tip / _twist
    q_aero = aero_cases.reshape(n_cases, -1) @ linear.shapes / omega2
    floor = np.where(kinds == "torsion", settings.perturbation_twist,
                     settings.perturbation_tip * L) / np.abs(unit)
    # no floor for the static corrections: they are stiff residual shapes, and a tip-sized
    # amplitude of one would be a large local curvature far outside the wing's load states
    floor = np.where(is_mode, floor, 0.0)
    amp = np.maximum(settings.perturbation_scale * np.sqrt(np.mean(q_aero**2, axis=0)), floor)
    case_loads = aero_cases.copy()
    for c in np.flatnonzero(perturbed):
        b = rng.uniform(-1, 1, linear.n) * amp * omega2  # modal force
        p = (M @ (linear.shapes @ b)).reshape(n_nodes, 6)
        p[clamped] = 0.0
        # keep the linear tip twist and chordwise displacement of the case modest: the inertial
        # patterns M phi of the coupled modes twist the wing, and chordwise loads on a strongly
        # bent wing drive it towards lateral-torsional buckling
        r0, rp = lin_resp(case_loads[c]), lin_resp(p)
        scale = 1.0
        for k, lim in ((1, settings.perturbation_max_chord * L), (2, settings.perturbation_max_twist)):
            total = abs(r0[k] + rp[k])
            if total > lim and abs(rp[k]) > 0:
                scale = min(scale, max(0.0, (lim - abs(r0[k])) / abs(rp[k])))
        case_loads[c] += scale * p
        d_tot = abs(lin_tip(case_loads[c]))
        if d_tot > settings.max_tip_deflection * L:  # keep the case within the training range
            case_loads[c] *= settings.max_tip_deflection * L / d_tot
    return case_loads


def _tip_test_loads(mesh: BeamMesh, fixed: np.ndarray, cases: np.ndarray,
                    settings: IdentificationSettings, lin_resp) -> np.ndarray:
    """Random follower tip loads (c, n_nodes, 6) for a share ``tip_load_fraction`` of the cases.

    Each is a tip force along the flap normal sized to up to ``tip_load_deflection`` x the case's
    own linear tip deflection, a tip chord force to up to 0.2 ``perturbation_max_chord`` x
    semispan of linear chordwise tip displacement (0.5 gave worse tip chord-force validation
    cases: the fit spent itself on strongly chord-bent states), and a tip torque to up to
    ``perturbation_max_twist`` / 2 of linear tip twist, each with a random sign.  A concentrated
    load twists a bent wing differently from a distributed one with the same modal force (the
    torque of a chord force grows with the height of its point of application above each
    section), so the ROM only represents tip loads if they are in its training family.
    Drawn from their own random stream: the other cases do not change with the share.
    """
    rng = np.random.default_rng([settings.seed, 1])
    n_cases, n_nodes = cases.shape[:2]
    L = wing_axes(mesh, fixed).semispan
    unit = tip_attachment_loads(mesh, fixed).T.reshape(3, n_nodes, 6)  # torque, flap, chord
    twist_per_torque = lin_resp(unit[0])[2]
    defl_per_force = lin_resp(unit[1])[0]
    chord_per_force = lin_resp(unit[2])[1]
    out = np.zeros_like(cases)
    for c in rng.permutation(n_cases)[: int(round(settings.tip_load_fraction * n_cases))]:
        u = rng.uniform(-1.0, 1.0, 3)
        d_case = abs(lin_resp(cases[c])[0])
        out[c] = (u[0] * 0.5 * settings.perturbation_max_twist / twist_per_torque * unit[0]
                  + u[1] * settings.tip_load_deflection * d_case / defl_per_force * unit[1]
                  + u[2] * 0.2 * settings.perturbation_max_chord * L / chord_per_force * unit[2])
    return out



def tip_attachment_loads(mesh: BeamMesh, fixed: np.ndarray) -> np.ndarray:
    """Unit tip loads (n_dof, 3) whose static responses are the residual attachment modes of the
    tip node: torque about the local span axis, force along the local flap normal, force along
    the local chord axis (nodal frame of the tip, :func:`simulator.rom.basis.node_frames`)."""
    axes = wing_axes(mesh, fixed)
    s0, c0, n0 = node_frames(mesh)[axes.tip]
    F = np.zeros((3, mesh.n_nodes, 6))
    F[0, axes.tip, 3:] = s0
    F[1, axes.tip, :3] = n0
    F[2, axes.tip, :3] = c0
    return F.reshape(3, -1).T


def static_correction_loads(mesh: BeamMesh, fixed: np.ndarray, aero_load: AeroLoad, modes: RomBasis,
                            source: StaticCorrectionSource = StaticCorrectionSource.AERO) -> np.ndarray:
    """Loads (n_dof, j) of the static correction vectors for ``source`` (in priority order)."""
    if source is StaticCorrectionSource.AERO:
        return correction_loads(mesh, fixed, aero_load, modes)
    tip = tip_attachment_loads(mesh, fixed)
    if source is StaticCorrectionSource.TIP:
        return tip
    return np.hstack([tip, correction_loads(mesh, fixed, aero_load, modes)])


def correction_loads(mesh: BeamMesh, fixed: np.ndarray, aero_load: AeroLoad, modes: RomBasis) -> np.ndarray:
    """Loads (n_dof, j) whose static responses make the static correction vectors, in order of
    priority: the aerodynamic load of the undeformed wing f0 = aero_load(0), its moment part (the
    distributed pitching moment), and the lift increment aero_load(theta phi_t) - f0 of each torsion
    mode phi_t of ``modes`` (scaled to a 1 degree tip twist).  Clamped nodes carry no load."""
    n_nodes = mesh.n_nodes
    clamped = np.unique(np.asarray(fixed, int) // 6)
    axes = wing_axes(mesh, fixed)
    f0 = np.asarray(aero_load(np.zeros((n_nodes, 6))), float).reshape(n_nodes, 6)
    out = [f0, np.concatenate([np.zeros((n_nodes, 3)), f0[:, 3:]], axis=1)]
    for i, k in enumerate(modes.kinds):
        if k != "torsion":
            continue
        unit = _mode_tip_scale(axes, modes.shapes[:, i], k)
        if abs(unit) < 1e-12:
            continue
        a = math.radians(1.0) / unit
        f = np.asarray(aero_load((a * modes.shapes[:, i]).reshape(n_nodes, 6)), float).reshape(n_nodes, 6)
        out.append(f - f0)
    F = np.stack(out, axis=0)
    F[:, clamped] = 0.0
    return F.reshape(len(out), -1).T



def _linear_tip_influence(mesh: BeamMesh, fixed: np.ndarray, axes: WingAxes):
    """f (n_nodes, 6) -> linear tip (deflection [m], chordwise displacement [m], twist [rad])."""
    K = stiffness_matrix(mesh)
    free = np.setdiff1d(np.arange(mesh.n_dof), fixed)
    chol = scipy.linalg.cho_factor(K[np.ix_(free, free)])
    sel = np.zeros((3, mesh.n_dof))
    tip = 6 * axes.tip
    sel[0, tip : tip + 3] = axes.frame[2]
    sel[1, tip : tip + 3] = axes.frame[1]
    sel[2, tip + 3 : tip + 6] = axes.frame[0]
    G = np.zeros((3, mesh.n_dof))
    G[:, free] = scipy.linalg.cho_solve(chol, sel[:, free].T).T  # K symmetric: influence rows

    def response(f: np.ndarray) -> np.ndarray:
        return G @ np.asarray(f, float).reshape(-1)

    return response
