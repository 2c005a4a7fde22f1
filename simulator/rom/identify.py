"""Identification of the nonlinear wing ROM from nonlinear static FE solutions (seed paper Eq. 6-7).

Procedure (:func:`identify_rom`)
--------------------------------
1. Linear modes of the clamped wing, classed flap / chord / torsion (:mod:`simulator.rom.basis`).
2. Test loads (:mod:`simulator.rom.training_loads`): generic follower loads by default
   (``load_family``), or the seed paper's Eq. 7: the aerodynamic load ``aero_load`` of deformed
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
   bending/torsion coordinates only (the spanwise equations add q_span1 q_j q_l with
   ``spanwise_quartic``).

Also here: the enforced-displacement restoring force of the FE at the ROM configuration
(:func:`enforced_restoring_force`) for the STEP cross-check of the coefficients.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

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

from .basis import RomBasis, build_basis, node_frames, spanwise_fields_from_solutions
from .condensation import condensation_loads, conjugate_modal_forces, stiffness_projector
from .energy import fit_energy_regression
from .energy_sos import fit_strain2
from .envelope import training_envelope
from .io import model_hash
from .model import ROM_VERSION, NonlinearROM, RomMetadata
from .polynomial import monomial_tables
from .regression import RegressionResult, fit_nonlinear_stiffness, monomial_mask
from .response import tip_response, wing_axes
from .rotations import state_coordinates
from .settings import (  # noqa: F401  (re-exported: the settings live with the identification's API)
    AeroLoad,
    Coupling,
    EnergyForm,
    IdentificationSettings,
    LoadFamily,
    RotationRecovery,
    SampleWeighting,
    SpanwiseSource,
    StaticCorrectionSource,
)
from .training_loads import (  # noqa: F401  (re-exported)
    correction_loads,
    generate_load_cases,
    static_correction_loads,
    tip_attachment_loads,
)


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
    # So the bending/torsion equations use monomials of the bending/torsion coordinates only; with
    # spanwise_quartic the spanwise equations add q_span1 q_j q_l (j, l bending), which on the
    # manifold are the quartic terms of the foreshortening (int (cos(theta) - 1) = -theta^2/2 +
    # theta^4/24 ...), but which also set the spanwise coordinates' own tangent stiffness.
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
                                    settings.tikhonov,
                                    fit_strain2 if settings.energy_form is EnergyForm.STRAIN2 else None)
    elif settings.spanwise_coupling is Coupling.SLAVED and span_idx:
        t = monomial_tables(basis.n)
        mask = monomial_mask(basis.n, span_idx + static_idx)
        is_span = np.isin(np.arange(basis.n), span_idx)
        has_static = np.isin(t.cubic, static_idx).any(axis=1)
        one_span_cubic = (is_span[t.cubic].sum(axis=1) == 1) & ~has_static
        # the quartic foreshortening through the first spanwise coordinate only (spanwise_quartic)
        one_span_cubic &= np.isin(t.cubic, span_idx[:1]).any(axis=1)
        mask_span = mask | np.concatenate([np.zeros(t.n_quad, bool), one_span_cubic & settings.spanwise_quartic])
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