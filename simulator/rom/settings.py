"""Settings of the wing ROM identification (:func:`simulator.rom.identify.identify_rom`).

All of them are stored in the ROM metadata and enter the ROM cache key.
"""

from __future__ import annotations

import json
import math
import dataclasses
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


class EnergyForm(Enum):
    """Form of the conservative ROM's strain energy (:mod:`simulator.rom.energy`)."""

    POLYNOMIAL = "polynomial"  # free cubic and quartic coefficients
    STRAIN2 = "strain2"  # second-order strain form, bounded below (:mod:`simulator.rom.energy_sos`)


_ENUM_FIELDS = {
    "mode_set": tuple(LinearModeSet),
    "static_coupling": (Coupling.FULL, Coupling.LINEAR, Coupling.RESIDUAL),
    "static_correction_source": tuple(StaticCorrectionSource),
    "spanwise_source": tuple(SpanwiseSource),
    "spanwise_coupling": (Coupling.SLAVED, Coupling.FULL),
    "sample_weighting": tuple(SampleWeighting),
    "rotation_recovery": tuple(RotationRecovery),
    "load_family": tuple(LoadFamily),
    "energy_form": tuple(EnergyForm),
}


AeroLoad = Callable[[np.ndarray], np.ndarray]
"""aero_load(shape_displacement (n_nodes, 6) [m, rad]) -> nodal force/moment (n_nodes, 6) [N, N m]
in the undeformed frame (applied as follower loads)."""


@dataclass(frozen=True)
class IdentificationSettings:
    """Settings of :func:`identify_rom` (all stored in the ROM metadata and in the cache key).

    The measurements behind each default are in docs/rom_training.md, not here.

    Basis (:mod:`simulator.rom.basis`)
    n_flap, n_chord, n_torsion : linear modes of each class (default 5, 3, 4)
    mode_set                   : "decoupled_ritz" (default: Ritz modes in the span of the flap,
                                 chord and torsion modes of the wing with its section mass on the
                                 elastic axis) or "coupled" (the eigenmodes)
    n_spanwise                 : spanwise (foreshortening) modes, 0 to leave them out (default 3)
    spanwise_source            : "quadratic" (-int phi_a' phi_b' of the bending modes, default) or
                                 "solutions" (POD of the FE axial fields)
    n_static_corrections       : static correction vectors K^-1 f of the loads of
                                 ``static_correction_source``, M-orthogonalised against the modes
                                 (:func:`simulator.rom.basis.static_correction_vectors`): residual
                                 flexibility the truncated modes miss (default 1: tip torque)
    static_correction_source   : "tip" (default: unit tip torque about the span axis, tip force
                                 along the flap normal, tip force along the chord, in that order,
                                 :func:`tip_attachment_loads`), "aero" (aero_load(0), its moment
                                 part and the lift increments of unit twist in each torsion mode,
                                 :func:`correction_loads`) or "tip_aero" (the tip loads, then these)

    Form of the fitted polynomial
    static_coupling            : how the static-correction coordinates enter: "residual"
                                 (default: linear only, in every equation including their own),
                                 "linear" (left out of the modes' equations, their own equations
                                 fitted) or "full" (like a mode)
    spanwise_coupling          : "slaved" (default: the bending/torsion equations carry monomials
                                 of the bending/torsion coordinates only; the spanwise coordinates
                                 enter linearly, driven by the bending) or "full" (every monomial,
                                 ill-determined off the data manifold)
    spanwise_quartic           : with "slaved", also fit q_span1 q_j q_l (j, l bending) in the
                                 spanwise equations: on the manifold the quartic terms of the
                                 foreshortening (the first spanwise coordinate only: see the doc)
    conservative               : identify a strain-energy polynomial (:mod:`simulator.rom.energy`,
                                 E2, E3 its derivatives: symmetric tangent) from implicit
                                 condensation states, dead loads K Phi lambda whose lambda are the
                                 linear modal responses of the test loads
                                 (:mod:`simulator.rom.condensation`); the axial field is condensed,
                                 so the basis has no spanwise modes and the foreshortening is
                                 recovered by the expansion X2, X3.  Designed and measured with
                                 :func:`conservative_settings`
    energy_form                : with ``conservative``: "polynomial" (default: free cubic and quartic
                                 coefficients) or "strain2" (1/2 e^T E1 e + 1/2 |R m2|^2 with the
                                 strains e = q + C m2(q) correct to second order: bounded below by
                                 construction, :mod:`simulator.rom.energy_sos`)
    condensation_sign_flip     : share of the condensation amplitudes lambda_j (other than the
                                 first flap mode's) given the opposite sign
    condensation_scale         : factor on the condensation amplitudes lambda (default 0.6)
    expansion                  : also fit the nonlinear expansion of the translations
                                 u_t - Phi_t q = X2 m2(q) + X3 m3(q) on the same samples
    rotation_recovery          : "inextensible" (finite rotations from the bending slope,
                                 model.py) or "linear" (R = exp(Phi_r q))

    Test loads (:mod:`simulator.rom.training_loads`)
    load_family                : "generic" (default: random lift distributions, pitching moments
                                 of either sign, chordwise forces forward or aft, point loads
                                 along the span) or "aero" (the seed paper's Eq. 7: the
                                 vortex-lattice loads of mode-shape combinations)
    generic_twist_ratio        : largest linear tip twist [rad] of a generic case's pitching moment
                                 per unit of its linear tip deflection / semispan (either sign)
    generic_chord_ratio        : largest chordwise force of a generic case / its lift, distributed
                                 and as a point load (either sign)
    generic_point_fraction     : share of generic cases with a point load at a random station
                                 between 20 % of the span and the tip
    max_tip_deflection         : largest linear tip deflection of a case / semispan
    min_tip_deflection         : smallest one (cases are spread between the two)
    increments_per_case        : continuation levels per case = samples per case
    sample_margin              : samples / unknowns per equation, and load cases / cubic monomials
    negative_fraction          : share of cases with the load reversed
    perturbed_fraction         : share of cases with modal perturbation forces added
    tip_load_fraction          : share of cases with random follower tip loads added (tip force,
                                 tip chord force, tip torque: :func:`_tip_test_loads`)
    tip_load_deflection        : largest share of a case's linear tip deflection from its tip force
    perturbation_scale         : modal perturbation amplitude / RMS modal response to the aero cases
    perturbation_tip           : floor of a perturbation's tip response (translational modes) / semispan
    perturbation_twist         : floor of a torsion-mode perturbation's tip twist [rad]
    perturbation_max_chord     : perturbations scaled down so the case's linear chordwise tip
                                 displacement stays below this / semispan
    perturbation_max_twist     : ... and its linear tip twist below this [rad]
    shape_bending_tip          : range of the flap-1 weight of the Eq. 7 load shapes (tip / semispan)
    shape_twist                : range of the torsion-1 weight of the Eq. 7 load shapes [rad]
    seed                       : random seed of the weights (identification is deterministic)

    Training states and regression (:mod:`simulator.rom.regression`)
    envelope_deflection, envelope_twist, envelope_chord : FE states with a tip deflection above
                                 envelope_deflection x max_tip_deflection, a tip twist above
                                 envelope_twist [rad] or a chordwise tip displacement above
                                 envelope_chord x semispan are left out of the fit
    tikhonov                   : relative ridge parameter of the regression
    sample_weighting           : "relative" (default: each sample of the bending/torsion equations
                                 weighted by 1 / |its modal load|) or "none"
    fe_tol                     : FE Newton tolerance
    """

    n_flap: int = 5
    n_chord: int = 3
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
    sample_margin: float = 3.0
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
    energy_form: EnergyForm = EnergyForm.POLYNOMIAL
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
        if self.energy_form is not EnergyForm.POLYNOMIAL and not self.conservative:
            raise ValueError("IdentificationSettings.energy_form applies to the conservative ROM only "
                             "(conservative=True)")
        if not self.condensation_scale > 0.0:
            raise ValueError("IdentificationSettings.condensation_scale must be > 0; "
                             f"got {self.condensation_scale!r}")

    def to_json(self) -> str:
        plain = {k: (v.value if isinstance(v, Enum) else v) for k, v in asdict(self).items()}
        return json.dumps(plain, sort_keys=True)


def conservative_settings(**changes) -> IdentificationSettings:
    """The settings the conservative (strain-energy) ROM was designed and measured with: the
    seed paper's Eq. 7 test loads, a 5 deg twist envelope, two chordwise modes and two samples
    per unknown (with the generic loads, the 15 deg envelope, or three chordwise modes and three
    samples per unknown, the flying wing's quartic energy is unbounded below within the 20 %
    release of tests/timesim/test_nonlinear_energy.py); ``changes`` replace any of them."""
    base = IdentificationSettings(conservative=True, load_family=LoadFamily.AERO,
                                  envelope_twist=math.radians(5.0), n_chord=2, sample_margin=2.0)
    return dataclasses.replace(base, **changes)
