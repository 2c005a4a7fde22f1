"""Identification of the nonlinear wing ROM from nonlinear static FE solutions (seed paper Eq. 6-7).

Procedure (:func:`identify_rom`)
--------------------------------
1. Linear modes of the clamped wing, classed flap / chord / torsion (:mod:`simulator.rom.basis`).
2. Test loads (:func:`generate_load_cases`, Eq. 7): the aerodynamic load ``aero_load`` of deformed
   shapes w = sum a_i phi_bend,i + sum a_j phi_tors,j with random weights, applied as *follower*
   loads (they turn with the nodes, as aerodynamic loads do), each scaled to a linear tip
   deflection between ``min_tip_deflection`` and ``max_tip_deflection`` of the semispan, a share
   with the opposite sign.  Lift does not excite chordwise bending and barely separates the flap
   modes from each other, so most cases (``perturbed_fraction``) add random modal test forces
   M phi_k b_k on every linear basis mode (the "combination" loads of Muravyov & Rizzi), so that
   the monomials that set the tangent about a bent state (flap x chord x torsion couplings) are
   seen by the regression; they are capped so the case's linear tip twist and chordwise
   displacement stay modest (strongly bent wings with chordwise load approach lateral-torsional
   buckling, which no cubic represents).
3. Each case is solved by the corotational FE (:func:`solve_training_states`) by continuation
   through ``increments_per_case`` load levels; each converged level inside the training envelope
   is a sample.  The levels of a case lie nearly on one ray of q-space, which only fixes the
   quadratic and cubic forms along it, so the number of cases is ``sample_margin`` x the number of
   cubic monomials (and x unknowns / levels at least).
4. Basis: the linear modes plus the spanwise modes (quadratic foreshortening fields by default,
   or the POD of the FE axial fields), :func:`simulator.rom.basis.build_basis`; optionally
   (``n_static_corrections``) static correction vectors K^-1 f of the undeformed-wing aero load
   etc. between the two (:func:`correction_loads`).
5. Projection q_k = (Phi^T M Phi)^-1 Phi^T M u_k of the FE state (translations, and the nodal
   rotations in the inextensible coordinates of :mod:`simulator.rom.rotations`), modal load
   F_k = Phi^T f_ext,k with f_ext the follower loads turned to the converged state, and the
   regression of E2, E3 on (q_k, F_k - E1 q_k) (:func:`fit_rom`).  The spanwise coordinates are
   slaved (see :func:`fit_rom`): the bending/torsion equations use monomials of the
   bending/torsion coordinates only, the spanwise equations add q_span q_j q_l.

Also here: the enforced-displacement restoring force of the FE at the ROM configuration
(:func:`enforced_restoring_force`) for the STEP cross-check of the coefficients.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Callable

import numpy as np
import scipy.linalg

from simulator.structure.assembly import assemble_vector, mass_matrix, stiffness_matrix
from simulator.structure.corotational import CorotationalModel, element_forces
from simulator.structure.mesh import BeamMesh
from simulator.structure.rotation import rotate_nodal_loads
from simulator.structure.statics import (
    NonConvergenceError,
    StaticLoad,
    solve_linear_static,
    solve_static,
)

from .basis import LinearModeSet, RomBasis, build_basis, node_frames, spanwise_fields_from_solutions
from .condensation import condensation_loads, conjugate_modal_forces, stiffness_projector
from .energy import fit_energy_regression
from .envelope import training_envelope
from .io import model_hash
from .model import ROM_VERSION, NonlinearROM, RomMetadata
from .polynomial import ModalPolynomial, monomial_tables, n_cubic, n_quadratic
from .regression import RegressionResult, fit_nonlinear_stiffness, monomial_mask
from .response import WingAxes, tip_response, wing_axes
from .rotations import state_coordinates

class SpanwiseSource(Enum):
    """Where the spanwise (foreshortening) modes come from."""

    SOLUTIONS = "solutions"  # POD of the FE axial displacement fields
    QUADRATIC = "quadratic"  # second-order foreshortening of the bending modes


class Coupling(Enum):
    """Which monomials a class of coordinates enters in the regression."""

    FULL = "full"  # every monomial
    SLAVED = "slaved"  # spanwise: only their own equations carry them (see IdentificationSettings)
    LINEAR = "linear"  # static corrections: linear terms only in the modes' equations
    RESIDUAL = "residual"  # static corrections: linear terms only, in their own equations too


class StaticCorrectionSource(Enum):
    """Which loads the static correction vectors K^-1 f are the responses to."""

    AERO = "aero"  # distributed aero loads (correction_loads)
    TIP = "tip"  # unit tip torque / flap force / chord force: residual attachment modes at the tip
    TIP_AERO = "tip_aero"  # the tip loads first, then the aero loads


class SampleWeighting(Enum):
    RELATIVE = "relative"  # bending/torsion equations weighted by 1 / |modal load| per sample
    NONE = "none"


class RotationRecovery(Enum):
    INEXTENSIBLE = "inextensible"  # finite rotations from the bending slope (model.py)
    LINEAR = "linear"  # R = exp(Phi_r q)


_ENUM_FIELDS = {
    "mode_set": tuple(LinearModeSet),
    "static_coupling": (Coupling.FULL, Coupling.LINEAR, Coupling.RESIDUAL),
    "static_correction_source": tuple(StaticCorrectionSource),
    "spanwise_source": tuple(SpanwiseSource),
    "spanwise_coupling": (Coupling.SLAVED, Coupling.FULL),
    "sample_weighting": tuple(SampleWeighting),
    "rotation_recovery": tuple(RotationRecovery),
}


AeroLoad = Callable[[np.ndarray], np.ndarray]
"""aero_load(shape_displacement (n_nodes, 6) [m, rad]) -> nodal force/moment (n_nodes, 6) [N, N m]
in the undeformed frame (applied as follower loads)."""


@dataclass(frozen=True)
class IdentificationSettings:
    """Settings of :func:`identify_rom` (all stored in the ROM metadata).

    n_flap, n_chord, n_torsion : linear modes of each class in the basis (default 5, 2, 4)
    mode_set                   : "decoupled_ritz" (default: Ritz modes in the span of the flap,
                                 chord and torsion modes of the wing with its section mass on the
                                 elastic axis, :mod:`simulator.rom.basis`) or "coupled" (the
                                 eigenmodes).  Measured on the reference flying wing, held-out
                                 lift + tip-force loads: the coupled basis misses 1.6-2.0 % of the
                                 linear tip twist with 3 torsion modes and 6 % with 4; the
                                 decoupled Ritz basis 0.1-0.4 % with 4
    n_spanwise                 : spanwise foreshortening modes (0 to leave them out; default 3).
                                 With two, as in the seed paper, the projection of the FE states
                                 misses 0.7-1.2 % of the wing's tip foreshortening and the 1 g
                                 aircraft (wing root moving with the centre body) is -2.5 % off;
                                 the third brings these to 0.1-0.3 % and -1.7 %.  They are
                                 slaved, so the third costs no load cases
    n_static_corrections       : static correction vectors added to the linear modes: linear static
                                 responses K^-1 f to the loads of ``static_correction_source``,
                                 M-orthogonalised against the modes
                                 (:func:`simulator.rom.basis.static_correction_vectors`); they
                                 recover the residual flexibility the truncated modes miss.
                                 Default 1: the tip-torque attachment mode.  The linear modes
                                 carry only part of the static twist of a concentrated tip torque
                                 (uniform bar, four torsion modes: 8/pi^2 (1 + 1/9 + 1/25 + 1/49)
                                 = 0.950; the reference flying wing's eleven Ritz modes: 0.86); with
                                 the attachment mode the held-out "uniform lift + tip force and tip
                                 torque" case of benchmarks/rom_vs_fe.py goes from 5.6-7.0 % twist
                                 error to 0.0-1.3 % up to 30 % (training draws seed 0-3), and the
                                 distributed-load cases stay within +-0.6 % of their error without it
    static_coupling            : how the static-correction coordinates enter the cubic:
                                 "residual" (default: linear only, in every equation including
                                 their own, whose nonlinear terms are zero and not fitted: pure
                                 residual flexibility, no extra load cases), "linear" (left out
                                 of the modes' equations, but their own equations get the fitted
                                 polynomial of the modes) or "full" (they enter the quadratic and
                                 cubic terms like a mode).  Measured on the flying wing with the
                                 tip-torque attachment (seeds 0-3, worst twist error up to 30 %):
                                 "residual" 1.4-3.2 %, "linear" 2.0-8.7 % (the fitted own equation
                                 picks up the load-dependent nonlinear content of the FE states'
                                 projection on a stiff local shape), "full" with all three tip
                                 attachments 16-29 % (their nonlinear couplings are barely excited
                                 by the training states, so they are not identified)
    static_correction_source   : "tip" (default: residual attachment modes of the tip node, the
                                 static responses to a unit tip torque about the span axis, a unit
                                 tip force along the flap normal and one along the chord axis, in
                                 that order, :func:`tip_attachment_loads`), "aero" (the
                                 aerodynamic load of the undeformed wing aero_load(0), its moment
                                 part and the lift increments of unit twist in each torsion mode,
                                 :func:`correction_loads`) or "tip_aero" (the tip loads, then the
                                 aero loads).  With "residual" coupling, the flap and chord force
                                 attachments as well (3) change the distributed-load cases by
                                 less than 0.4 % but raise the worst foreshortening error of one
                                 draw from 1.9 % to 2.3 %
    spanwise_source            : "solutions" (POD of the FE axial fields) or "quadratic"
                                 (-int phi_a' phi_b' of the bending modes)
    spanwise_coupling          : "slaved" (monomials of the bending/torsion coordinates only: the
                                 spanwise coordinates enter linearly, driven by the bending) or
                                 "full" (every monomial, ill-determined off the data manifold)
    max_tip_deflection         : largest linear tip deflection of a case / semispan (0.55: the
                                 follower loads stiffen, so the nonlinear FE states then reach
                                 0.5-0.6 and cover the 40 % validation states; with 0.45 they
                                 stopped near 0.4 and the ROM's 40 % twist was 13-16 % off)
    min_tip_deflection         : smallest one (cases are spread between the two)
    increments_per_case        : continuation levels per case = samples per case
    sample_margin              : samples / unknowns per equation, and load cases (rays) / cubic
                                 monomials
    negative_fraction          : share of cases with the load reversed
    perturbed_fraction         : share of cases with modal perturbation forces added
    tip_load_fraction          : share of cases with random follower tip loads added (tip force,
                                 tip chord force, tip torque: :func:`_tip_test_loads`).  Default
                                 0.8; with 0 the held-out tip-load cases on the flying wing had
                                 5-7 % twist error at 30 %
    tip_load_deflection        : largest share of a case's linear tip deflection from its tip force
    perturbation_scale         : modal perturbation amplitude / RMS modal response to the aero cases
    perturbation_tip           : floor of a perturbation's tip response (translational modes) / semispan
    perturbation_twist         : floor of a torsion-mode perturbation's tip twist [rad]
    perturbation_max_chord     : perturbations scaled down so the case's linear chordwise tip
                                 displacement stays below this / semispan
    perturbation_max_twist     : ... and its linear tip twist below this [rad]
    shape_bending_tip          : range of the flap-1 weight of the load shapes (tip / semispan);
                                 small: vortex-lattice loads of strongly bent shapes gave much
                                 worse ROMs (0.4: tangent errors 11-13 %, twist 30 %)
    shape_twist                : range of the torsion-1 weight of the load shapes [rad]
    envelope_deflection, envelope_twist, envelope_chord : training envelope; FE states with a
                                 tip deflection above envelope_deflection x max_tip_deflection,
                                 a tip twist above envelope_twist [rad] or a chordwise tip
                                 displacement above envelope_chord x semispan are left out.
                                 The cubic does not represent strongly twisted bent states, and
                                 fitting them spoils the torsion equations where the wing works:
                                 on the reference flying wing (held-out cases of
                                 benchmarks/rom_vs_fe.py, training draws seed 0-3, with
                                 perturbation_max_chord 0.0125), lowering envelope_twist from 10
                                 to 5 deg took the worst twist error up to 30 % from 1.3-5.7 % to
                                 1.6-3.1 % and at 40 % from 1.3-14.5 % to 2.3-7.6 % (3.5 deg:
                                 worse again, 10 % fewer samples).  The previous 0.015 / 10 deg
                                 gave 0.8-5.3 % and 1.1-23.8 % (seeds 0-2)
    tikhonov                   : relative ridge parameter of the regression
    sample_weighting           : "relative" (in the bending/torsion equations each sample is
                                 weighted by 1 / |its modal load|, so the fit residual is relative
                                 per sample) or "none"
    expansion                  : also fit the nonlinear expansion of the translations
                                 u_t - Phi_t q = X2 m2(q) + X3 m3(q) on the same samples
    rotation_recovery          : "inextensible" (finite rotations from the bending slope, see
                                 model.py) or "linear" (R = exp(Phi_r q))
    conservative               : identify a strain-energy polynomial (:mod:`simulator.rom.energy`,
                                 E2, E3 its derivatives: symmetric tangent, no circulatory
                                 structural force) on the same samples, instead of the
                                 per-equation regression of Eq. 6.  The axial field is condensed
                                 (U_c(q_b) = min over it, which the FE's relaxed states realise):
                                 the basis has no spanwise modes (``n_spanwise``,
                                 ``spanwise_coupling`` are not used) and the foreshortening is
                                 recovered by the nonlinear expansion X2, X3 (``expansion`` on).
                                 The training states are then those of implicit condensation:
                                 dead loads K Phi lambda (:mod:`simulator.rom.condensation`),
                                 whose lambda are the linear modal responses of the test loads
                                 above; their modal loads E1 lambda are the gradient of the
                                 condensed energy in q = P_K u.  Measured on the tapered test
                                 wing (seed 0): energy-fit residual 3 % with these states, 26 %
                                 with the follower test loads' states (which are not a gradient
                                 in these coordinates)
    condensation_sign_flip     : share of the condensation loads' lambda_j (other than the first
                                 flap mode's) given the opposite sign, so that the amplitudes of
                                 the higher modes are not tied to the first's (both signs of
                                 twist and chordwise bending)
    condensation_scale         : factor on the amplitudes lambda of the condensation loads (0.6:
                                 on the tapered test wing, seed 0, validation set, the energy-fit
                                 residual is 2.8 % and the worst twist error at 10 % tip
                                 deflection 6.6 %; with 1.0 7.3 % and 18.7 %: a quartic energy
                                 fitted to the largest dead-load states misrepresents the small)
    seed                       : random seed of the weights (identification is deterministic)
    fe_tol                     : FE Newton tolerance
    """

    n_flap: int = 5
    n_chord: int = 2
    n_torsion: int = 4
    mode_set: LinearModeSet = LinearModeSet.DECOUPLED_RITZ
    n_spanwise: int = 3
    n_static_corrections: int = 1
    static_coupling: Coupling = Coupling.RESIDUAL
    static_correction_source: StaticCorrectionSource = StaticCorrectionSource.TIP
    spanwise_source: SpanwiseSource = SpanwiseSource.QUADRATIC
    spanwise_coupling: Coupling = Coupling.SLAVED
    max_tip_deflection: float = 0.55
    min_tip_deflection: float = 0.15
    increments_per_case: int = 4
    sample_margin: float = 1.0
    negative_fraction: float = 0.25
    perturbed_fraction: float = 0.8
    tip_load_fraction: float = 0.8
    tip_load_deflection: float = 0.3
    perturbation_scale: float = 0.1
    perturbation_tip: float = 0.02
    perturbation_twist: float = math.radians(2.0)
    perturbation_max_chord: float = 0.0125
    perturbation_max_twist: float = math.radians(3.0)
    shape_bending_tip: float = 0.1
    shape_twist: float = math.radians(3.0)
    envelope_deflection: float = 1.15
    envelope_twist: float = math.radians(5.0)
    envelope_chord: float = 0.05
    tikhonov: float = 1e-7
    sample_weighting: SampleWeighting = SampleWeighting.RELATIVE
    expansion: bool = False
    rotation_recovery: RotationRecovery = RotationRecovery.INEXTENSIBLE
    conservative: bool = False
    condensation_sign_flip: float = 0.5
    condensation_scale: float = 0.6
    seed: int = 0
    fe_tol: float = 1e-9

    def __post_init__(self) -> None:
        for name, allowed in _ENUM_FIELDS.items():
            value = getattr(self, name)
            if value not in allowed:
                names = ", ".join(f"{type(a).__name__}.{a.name}" for a in allowed)
                raise TypeError(f"IdentificationSettings.{name} must be one of {names}; got {value!r}")
        if not 0.0 <= self.condensation_sign_flip <= 1.0:
            raise ValueError("IdentificationSettings.condensation_sign_flip must be in [0, 1]; "
                             f"got {self.condensation_sign_flip!r}")
        if not self.condensation_scale > 0.0:
            raise ValueError("IdentificationSettings.condensation_scale must be > 0; "
                             f"got {self.condensation_scale!r}")

    def to_json(self) -> str:
        plain = {k: (v.value if isinstance(v, Enum) else v) for k, v in asdict(self).items()}
        return json.dumps(plain, sort_keys=True)


@dataclass(frozen=True)
class TrainingData:
    """Samples of the regression.

    q             : (k, n)        projected modal coordinates
    modal_force   : (k, n)        Phi^T f_ext at the converged state
    displacement  : (k, n_dof)    FE state: translations and (inextensible) rotation coordinates
    nodal_load    : (k, n_dof)    external (follower) load at the converged state, global frame
    load_factor   : (k,)          continuation level within the case (0, 1]
    case          : (k,) int      load case index
    tip_deflection: (k,)          FE tip deflection / semispan
    static_loads  : (n_dof, j)    loads of the static correction vectors (:func:`correction_loads`),
                                  or None
    """

    q: np.ndarray
    modal_force: np.ndarray
    displacement: np.ndarray
    nodal_load: np.ndarray
    load_factor: np.ndarray
    case: np.ndarray
    tip_deflection: np.ndarray
    static_loads: np.ndarray | None = None


@dataclass(frozen=True)
class Identification:
    """Result of :func:`identify_rom`: the ROM plus everything needed to judge it.

    rom, basis, regression, data : see their classes
    case_loads : (c, n_nodes, 6)  follower loads of each case at load factor 1
    timings    : seconds spent per stage
    """

    rom: NonlinearROM
    basis: RomBasis
    regression: RegressionResult
    data: TrainingData
    case_loads: np.ndarray
    timings: dict = field(default_factory=dict)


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


def solve_fe_path(mesh: BeamMesh, fixed: np.ndarray, follower: np.ndarray, levels: np.ndarray,
                  tol: float = 1e-9, dead: bool = False) -> list:
    """Nonlinear FE solutions under ``level * follower`` for increasing ``levels`` (continuation);
    ``dead``: the load keeps its direction instead.

    Returns [(level, StaticSolution), ...] for the levels reached; stops at the first level the
    FE cannot converge to (a limit point or bifurcation of that load case).
    """
    out, prev = [], None
    load = StaticLoad(dead=np.asarray(follower, float)) if dead else StaticLoad(follower=np.asarray(follower, float))
    for lam in levels:
        try:
            # few cuts: a case that runs into a limit point is cut short rather than crept along
            prev = solve_static(mesh, fixed, load, load_factor=float(lam), n_steps=1, tol=tol,
                                max_iter=20, max_cuts=3, initial=prev)
        except NonConvergenceError:
            break
        out.append((float(lam), prev))
    return out


def generate_load_cases(
    mesh: BeamMesh,
    fixed: np.ndarray,
    aero_load: AeroLoad,
    settings: IdentificationSettings,
    linear: RomBasis,
    M: np.ndarray,
) -> np.ndarray:
    """Follower test loads (c, n_nodes, 6) of the identification (Eq. 7 plus modal perturbations).

    linear : the linear-mode part of the basis (no spanwise modes); M : (n_dof, n_dof) mass.
    """
    rng = np.random.default_rng(settings.seed)
    axes = wing_axes(mesh, fixed)
    L = axes.semispan
    n_static = sum(lab.startswith("static") for lab in linear.labels)
    n_fit = (linear.n - (n_static if settings.static_coupling is not Coupling.FULL else 0)
             + (settings.n_spanwise if settings.spanwise_coupling is Coupling.FULL else 0))
    unknowns = n_quadratic(n_fit) + n_cubic(n_fit)
    n_inc = max(1, settings.increments_per_case)
    # the levels of one case lie (nearly) on one ray in q-space, and a ray only fixes the values of
    # the quadratic and the cubic form along it: the cubic needs as many rays as cubic monomials
    n_cases = int(math.ceil(settings.sample_margin * max(unknowns / n_inc, n_cubic(n_fit))))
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
    targets = np.linspace(settings.min_tip_deflection, settings.max_tip_deflection, n_cases)
    rng.shuffle(targets)
    signs = np.ones(n_cases)
    signs[rng.permutation(n_cases)[: int(round(settings.negative_fraction * n_cases))]] = -1.0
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


def solve_training_states(
    mesh: BeamMesh, fixed: np.ndarray, case_loads: np.ndarray, settings: IdentificationSettings,
    dead: bool = False,
) -> tuple[TrainingData, dict]:
    """Nonlinear FE solutions of every case at every level, inside the training envelope
    (follower loads, or fixed-direction loads with ``dead``).

    Returns (TrainingData with q / modal_force left empty (0, 0), counts of left-out states).
    """
    axes = wing_axes(mesh, fixed)
    L = axes.semispan
    span_axis = _span_axis(mesh, settings)
    levels = np.arange(1, max(1, settings.increments_per_case) + 1) / max(1, settings.increments_per_case)
    U, Fext, lam_k, case_k, tip_k = [], [], [], [], []
    counts = {"dropped_samples": 0, "unreached_levels": 0, "outside_envelope": 0}
    for c, load in enumerate(case_loads):
        path = solve_fe_path(mesh, fixed, load, levels, tol=settings.fe_tol, dead=dead)
        counts["unreached_levels"] += len(levels) - len(path)  # limit point of the case
        for lam, sol in path:
            tr = tip_response(axes, sol.displacement, sol.rotation)
            chord = abs(float(sol.displacement[axes.tip] @ axes.frame[1])) / L
            if (abs(tr.deflection) > settings.envelope_deflection * settings.max_tip_deflection * L
                    or abs(tr.twist) > settings.envelope_twist or chord > settings.envelope_chord):
                counts["outside_envelope"] += 1  # e.g. a case driven into lateral-torsional buckling
                continue
            try:
                U.append(state_coordinates(sol.displacement, sol.rotation, span_axis).ravel())
            except ValueError:  # bent through 90 degrees: outside what the ROM represents
                counts["dropped_samples"] += 1
                continue
            Fext.append((lam * (load if dead else rotate_nodal_loads(sol.rotation, load))).ravel())
            lam_k.append(lam)
            case_k.append(c)
            tip_k.append(tr.deflection / L)
    empty = np.zeros((len(U), 0))
    data = TrainingData(empty, empty, np.array(U), np.array(Fext), np.array(lam_k),
                        np.array(case_k, int), np.array(tip_k))
    return data, counts


def _span_axis(mesh: BeamMesh, settings: IdentificationSettings) -> np.ndarray | None:
    return node_frames(mesh)[:, 0] if settings.rotation_recovery is RotationRecovery.INEXTENSIBLE else None


def fit_rom(
    mesh: BeamMesh,
    fixed: np.ndarray,
    data: TrainingData,
    settings: IdentificationSettings,
) -> tuple[NonlinearROM, RomBasis, RegressionResult, TrainingData]:
    """Basis, projection and regression from FE training states (steps 4-5 of the module doc).

    The FE states do not depend on the spanwise modes, so one set of states can be refitted with
    other basis or regression settings (e.g. without the spanwise modes).  Returns
    (rom, basis, regression, data with q and modal_force filled in).
    """
    fixed = np.asarray(getattr(fixed, "fixed", fixed), int)
    K = stiffness_matrix(mesh)
    M = mass_matrix(mesh)
    U = data.displacement
    fields = None
    if settings.n_spanwise > 0 and settings.spanwise_source is SpanwiseSource.SOLUTIONS:
        fields = spanwise_fields_from_solutions(mesh, U)
    if settings.n_static_corrections > 0 and data.static_loads is None:
        raise ValueError("n_static_corrections > 0 needs TrainingData.static_loads (identify_rom)")
    basis = build_basis(mesh, K, M, fixed, n_flap=settings.n_flap, n_chord=settings.n_chord,
                        n_torsion=settings.n_torsion,
                        n_spanwise=0 if settings.conservative else settings.n_spanwise,
                        spanwise_fields=fields, n_static=settings.n_static_corrections,
                        static_loads=data.static_loads, mode_set=settings.mode_set)
    # the conservative ROM's coordinates are the K-projection (condensation, :mod:`.condensation`)
    projector = stiffness_projector(basis, K) if settings.conservative else basis.projector
    Q = U @ projector.T
    Fm = data.nodal_load @ basis.shapes
    E1 = basis.stiffness
    B = Fm - Q @ E1.T
    if settings.sample_weighting is SampleWeighting.RELATIVE:
        # every sample's residual relative to its own modal load: the small and moderate states
        # (which fix the quadratic terms, e.g. the bending-torsion couplings that set the twist)
        # count as much as the largest ones
        load_norm = np.linalg.norm(Fm[:, [i for i, k in enumerate(basis.kinds) if k != "spanwise"]], axis=1)
        weights = 1.0 / np.maximum(load_norm, 1e-12 * max(load_norm.max(), 1e-300))
    else:
        weights = None
    # Slaved spanwise coordinates: the FE states lie on the relaxed manifold where q_span is a
    # function of the bending coordinates (to second order -1/2 int w'^2), so monomials containing
    # q_span are collinear with bending-only ones in the bending equations, and derivatives off
    # the manifold are not determined by the data (spurious, even negative, tangent stiffness).
    # So the bending/torsion equations use monomials of the bending/torsion coordinates only, and
    # the spanwise equations add q_span q_j q_l (j, l bending), which on the manifold are the
    # quartic terms of the foreshortening (int (cos(theta) - 1) = -theta^2/2 + theta^4/24 ...).
    # Static corrections with "residual" coupling are residual flexibility only: their equations
    # stay linear (E2, E3 rows zero) and are not fitted.
    span_idx = [i for i, k in enumerate(basis.kinds) if k == "spanwise"]
    static_idx = ([i for i, lab in enumerate(basis.labels) if lab.startswith("static")]
                  if settings.static_coupling is not Coupling.FULL else [])
    linear_rows = static_idx if settings.static_coupling is Coupling.RESIDUAL else []
    bend_idx = [i for i, k in enumerate(basis.kinds) if k != "spanwise" and i not in linear_rows]
    mask = monomial_mask(basis.n, static_idx) if static_idx else None
    if settings.conservative:
        X2, X3 = _expansion(mesh, fixed, Q, U, basis, mask, settings.tikhonov)
        # condensed energy of the bending/torsion coordinates; static corrections (other than
        # "full") are residual flexibility in it.  The modal loads conjugate to q through the
        # displacement map u(q) = Phi q + X(q): J(q)^T f (follower_modal_load)
        tn = monomial_tables(basis.n)
        kin = NonlinearROM.build(basis.shapes, projector, basis.mass, E1, np.zeros((basis.n, tn.n_quad)),
                                 np.zeros((basis.n, tn.n_cubic)), fixed, mesh.nodes, None, X2, X3,
                                 _span_axis(mesh, settings))  # the kinematics only
        Fm = conjugate_modal_forces(kin, Q, data.nodal_load)
        reg = fit_energy_regression(Q, Fm, E1, static_idx,
                                    settings.sample_weighting is SampleWeighting.RELATIVE,
                                    settings.tikhonov)
    elif settings.spanwise_coupling is Coupling.SLAVED and span_idx:
        t = monomial_tables(basis.n)
        mask = monomial_mask(basis.n, span_idx + static_idx)
        is_span = np.isin(np.arange(basis.n), span_idx)
        has_static = np.isin(t.cubic, static_idx).any(axis=1)
        one_span_cubic = (is_span[t.cubic].sum(axis=1) == 1) & ~has_static
        mask_span = mask | np.concatenate([np.zeros(t.n_quad, bool), one_span_cubic])
        reg_b = fit_nonlinear_stiffness(Q, B[:, bend_idx], tikhonov=settings.tikhonov, include=mask,
                                        weights=weights, labels=basis.labels)
        # the spanwise equations stay unweighted: the foreshortening matters most where it is
        # largest, and its leading (quadratic) coefficients are well determined anyway
        reg_s = fit_nonlinear_stiffness(Q, B[:, span_idx], tikhonov=settings.tikhonov,
                                        include=mask_span, labels=basis.labels)
        reg = _merge_regressions(basis.n, B, bend_idx, reg_b, span_idx, reg_s)
    else:
        fit_idx = [i for i in range(basis.n) if i not in linear_rows]
        reg_f = fit_nonlinear_stiffness(Q, B[:, fit_idx], tikhonov=settings.tikhonov, weights=weights,
                                        include=mask, labels=basis.labels)
        reg = _merge_regressions(basis.n, B, fit_idx, reg_f, [], None)
    if not settings.conservative:
        X2, X3 = (_expansion(mesh, fixed, Q, U, basis, mask, settings.tikhonov)
                  if settings.expansion else (None, None))
    meta = RomMetadata(
        model_hash=model_hash(mesh, fixed),
        settings=settings.to_json(),
        fit_residual=reg.relative_residual,
        condition_number=reg.condition_number,
        version=ROM_VERSION,
        labels=basis.labels,
        conservative=settings.conservative,
    )
    rom = NonlinearROM.build(basis.shapes, projector, basis.mass, E1, reg.E2, reg.E3, fixed,
                             mesh.nodes, meta, X2, X3, _span_axis(mesh, settings),
                             training_envelope(Q))
    return rom, basis, reg, dataclasses.replace(data, q=Q, modal_force=Fm)


def _expansion(mesh: BeamMesh, fixed: np.ndarray, Q: np.ndarray, U: np.ndarray, basis: RomBasis,
               mask: np.ndarray | None, tikhonov: float) -> tuple[np.ndarray, np.ndarray]:
    """The nonlinear displacement expansion (X2, X3) of the translations outside the basis,
    fitted on the training states (U - Q Phi^T; rotations come from the kinematic map)."""
    exp_fit = fit_nonlinear_stiffness(Q, U - Q @ basis.shapes.T, tikhonov=tikhonov, include=mask)
    X2, X3 = exp_fit.E2, exp_fit.E3
    rot_rows = (np.arange(mesh.n_dof) % 6) >= 3
    X2[fixed], X3[fixed] = 0.0, 0.0
    X2[rot_rows], X3[rot_rows] = 0.0, 0.0
    return X2, X3


def identify_rom(
    mesh: BeamMesh,
    fixed: np.ndarray,
    aero_load: AeroLoad,
    settings: IdentificationSettings = IdentificationSettings(),
) -> Identification:
    """Identify the cubic modal ROM of a clamped wing by regression on nonlinear FE statics.

    mesh      : the wing (root clamped by ``fixed``; the tip is the node farthest from the root)
    fixed     : (k,) constrained DOFs, or a ``Constraints``
    aero_load : shape displacement (n_nodes, 6) -> nodal loads (n_nodes, 6) of the deformed shape,
                applied as follower loads (the vortex lattice, simulator.aero.air_loads.wing_test_load,
                for an aircraft model; the tapered test wing uses a strip-theory stand-in)
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    fixed = np.asarray(getattr(fixed, "fixed", fixed), int)
    M = mass_matrix(mesh)
    K = stiffness_matrix(mesh)
    static_loads = None
    if settings.n_static_corrections > 0:
        modes = build_basis(mesh, K, M, fixed, n_flap=settings.n_flap, n_chord=settings.n_chord,
                            n_torsion=settings.n_torsion, n_spanwise=0, mode_set=settings.mode_set)
        static_loads = static_correction_loads(mesh, fixed, aero_load, modes,
                                               settings.static_correction_source)
    linear = build_basis(mesh, K, M, fixed, n_flap=settings.n_flap,
                         n_chord=settings.n_chord, n_torsion=settings.n_torsion, n_spanwise=0,
                         n_static=settings.n_static_corrections, static_loads=static_loads,
                         mode_set=settings.mode_set)
    # residual-flexibility corrections are not identified: the test loads perturb the modes only
    load_basis = modes if static_loads is not None and settings.static_coupling is Coupling.RESIDUAL else linear
    case_loads = generate_load_cases(mesh, fixed, aero_load, settings, load_basis, M)
    if settings.conservative:  # implicit condensation: dead loads K Phi lambda
        case_loads = condensation_loads(K, linear, settings.condensation_scale * case_loads,
                                        settings.condensation_sign_flip,
                                        np.random.default_rng([settings.seed, 2]), fixed)
    timings["loads_s"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    data, counts = solve_training_states(mesh, fixed, case_loads, settings, dead=settings.conservative)
    data = dataclasses.replace(data, static_loads=static_loads)
    timings["fe_s"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    rom, basis, reg, data = fit_rom(mesh, fixed, data, settings)
    timings["regression_s"] = time.perf_counter() - t2
    timings["total_s"] = time.perf_counter() - t0
    timings.update(counts)
    return Identification(rom, basis, reg, data, case_loads, timings)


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


def _merge_regressions(n, B, rows_a, reg_a, rows_b, reg_b) -> RegressionResult:
    """One RegressionResult from fits of two groups of equations (rows_a, rows_b; reg_b may be
    None for no second group).  Rows in neither group keep zero E2, E3 (linear equations) and
    report a nan equation residual."""
    E2 = np.zeros((n, reg_a.E2.shape[1]))
    E3 = np.zeros((n, reg_a.E3.shape[1]))
    eq = np.full(n, np.nan)
    fits = [(rows_a, reg_a)] + ([(rows_b, reg_b)] if reg_b is not None else [])
    total = 0.0
    for rows, reg in fits:
        E2[rows], E3[rows], eq[rows] = reg.E2, reg.E3, reg.equation_residual
        total += (reg.relative_residual * np.linalg.norm(B[:, rows])) ** 2
    # the linear rows' residual is the whole of their nonlinear force
    linear_rows = np.setdiff1d(np.arange(n), np.concatenate([np.asarray(r, int) for r, _ in fits]))
    total += np.linalg.norm(B[:, linear_rows]) ** 2
    total = np.sqrt(total) / max(np.linalg.norm(B), np.finfo(float).tiny)
    regs = [reg for _, reg in fits]
    return RegressionResult(
        E2=E2, E3=E3, scale=reg_a.scale, relative_residual=float(total), equation_residual=eq,
        condition_number=max(r.condition_number for r in regs),
        effective_condition=max(r.effective_condition for r in regs),
        rank=min(r.rank for r in regs), n_samples=reg_a.n_samples,
        n_unknowns=max(r.n_unknowns for r in regs), tikhonov=reg_a.tikhonov,
        singular_values=reg_a.singular_values,
        undetermined=tuple(sorted(set().union(*(r.undetermined for r in regs)))),
    )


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


# ---- enforced displacements (STEP cross-check) ---------------------------------------------------
def enforced_restoring_force(mesh: BeamMesh, rom: NonlinearROM) -> Callable[[np.ndarray], np.ndarray]:
    """q -> Phi^T f_int(u(q)) - E1 q: the nonlinear modal restoring force of the corotational FE at
    the prescribed configuration of the ROM state q (translations from the basis, nodal rotations
    from :meth:`NonlinearROM.rotations`).  Projected with plain Phi^T, the convention of the
    regression's modal loads Phi^T f_ext; unlike the regression data, nothing outside the basis
    relaxes (a Galerkin projection)."""
    model = CorotationalModel.from_mesh(mesh)
    Phi = rom.basis
    n_nodes = mesh.n_nodes

    def restoring(q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, float)
        u = rom.recover(q)
        fe, _ = element_forces(model, u[:, :3], rom.rotations(q), tangent=False)
        f = assemble_vector(fe, model.dofs, model.n_dof)
        return Phi.T @ f - rom.E1 @ q

    return restoring


def fe_linear_solution(mesh: BeamMesh, fixed: np.ndarray, follower: np.ndarray):
    """Small-displacement FE solution (for the small-load-limit check)."""
    return solve_linear_static(mesh, fixed, StaticLoad(follower=follower))
