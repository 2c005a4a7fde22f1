"""Settings of the wing ROM identification (:func:`simulator.rom.identify.identify_rom`).

All of them are stored in the ROM metadata and enter the ROM cache key.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from enum import Enum
from typing import Callable

import numpy as np

from .basis import LinearModeSet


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


class LoadFamily(Enum):
    """Which test loads the identification applies (:mod:`simulator.rom.training_loads`)."""

    GENERIC = "generic"  # random lift distributions, pitching moments, chordwise and point loads
    AERO = "aero"  # Eq. 7: the aerodynamic loads of mode-shape combinations, plus perturbations


_ENUM_FIELDS = {
    "mode_set": tuple(LinearModeSet),
    "static_coupling": (Coupling.FULL, Coupling.LINEAR, Coupling.RESIDUAL),
    "static_correction_source": tuple(StaticCorrectionSource),
    "spanwise_source": tuple(SpanwiseSource),
    "spanwise_coupling": (Coupling.SLAVED, Coupling.FULL),
    "sample_weighting": tuple(SampleWeighting),
    "rotation_recovery": tuple(RotationRecovery),
    "load_family": tuple(LoadFamily),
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
    spanwise_quartic           : with "slaved", also fit q_span1 q_j q_l (j, l bending; the first
                                 spanwise coordinate only) in the spanwise equations: on the
                                 manifold the quartic terms of the foreshortening.  These terms
                                 are also the spanwise coordinates' own tangent stiffness
                                 E1_ss + c q_j q_l; with q_span_k q_j q_l of every spanwise
                                 coordinate (nearly collinear columns) the fitted c drove it to
                                 -1e8 (span3, 30-40 % of the span, flying wing), a spurious
                                 bifurcation that stopped the ROM's static solve.  Without any,
                                 the least-squares quadratic absorbs the quartic term and the
                                 uniform wing's foreshortening at 10 % is 2.5 % off
    load_family                : "generic" (default) or "aero" (the seed paper's Eq. 7), the test
                                 loads of :mod:`simulator.rom.training_loads`.  Generic cases are
                                 follower loads of the families a wing carries: a distributed lift
                                 of random spanwise shape, a distributed pitching moment of either
                                 sign, a chordwise force forward or aft, and point loads along the
                                 span (flap force, chord force, torque); the Eq. 7 loads are the
                                 vortex-lattice loads of mode-shape combinations, whose twist and
                                 moment follow the lift.  Figures for both in docs/rom_training.md
    generic_twist_ratio        : largest linear tip twist [rad] of a generic case's pitching moment
                                 per unit of its linear tip deflection / semispan (either sign)
    generic_chord_ratio        : largest chordwise force of a generic case / its lift, distributed
                                 and as a point load (either sign)
    generic_point_fraction     : share of generic cases with a point load at a random station
                                 between 20 % of the span and the tip
    max_tip_deflection         : largest linear tip deflection of a case / semispan (0.55: the
                                 follower loads stiffen, so the nonlinear FE states then reach
                                 0.5-0.6 and cover the 40 % validation states; with 0.45 they
                                 stopped near 0.4 and the ROM's 40 % twist was 13-16 % off)
    min_tip_deflection         : smallest one (cases are spread between the two)
    increments_per_case        : continuation levels per case = samples per case
    sample_margin              : samples / unknowns per equation, and load cases (rays) / cubic
                                 monomials (default 2: with 1 the worst twist to 30 % of the
                                 five training draws spread over 1.4-6.5 %, and some draws met
                                 spurious bifurcations at 40 %; docs/rom_training.md)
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
                                 envelope_twist is 15 deg: on the calibrated flying wing (GJ =
                                 0.22 EI_flap) held-out loads at 40 % of the span twist the tip by
                                 up to 10 deg, and a 5 deg cut left them outside the training
                                 states.  The history below is of the first design (Eq. 7 loads).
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
                                 in these coordinates).  Measured with load_family "aero" and
                                 envelope_twist 5 deg (as tests/timesim/test_nonlinear_energy.py
                                 and benchmarks/rom_vs_fe.py --conservative use it): with the
                                 generic loads or the 15 deg envelope, the flying wing's quartic
                                 energy is unbounded below already at 20 % of the span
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
    spanwise_quartic: bool = True
    load_family: LoadFamily = LoadFamily.GENERIC
    generic_twist_ratio: float = 0.4
    generic_chord_ratio: float = 0.06
    generic_point_fraction: float = 0.5
    max_tip_deflection: float = 0.55
    min_tip_deflection: float = 0.15
    increments_per_case: int = 4
    sample_margin: float = 2.0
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
    envelope_twist: float = math.radians(15.0)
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
        for name in ("generic_twist_ratio", "generic_chord_ratio"):
            if not 0.0 <= getattr(self, name) < math.inf:
                raise ValueError(f"IdentificationSettings.{name} must be finite and >= 0; got {getattr(self, name)!r}")
        if not 0.0 <= self.generic_point_fraction <= 1.0:
            raise ValueError("IdentificationSettings.generic_point_fraction must be in [0, 1]; "
                             f"got {self.generic_point_fraction!r}")
        if not 0.0 <= self.condensation_sign_flip <= 1.0:
            raise ValueError("IdentificationSettings.condensation_sign_flip must be in [0, 1]; "
                             f"got {self.condensation_sign_flip!r}")
        if not self.condensation_scale > 0.0:
            raise ValueError("IdentificationSettings.condensation_scale must be > 0; "
                             f"got {self.condensation_scale!r}")

    def to_json(self) -> str:
        plain = {k: (v.value if isinstance(v, Enum) else v) for k, v in asdict(self).items()}
        return json.dumps(plain, sort_keys=True)
