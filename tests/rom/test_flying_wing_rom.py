"""The reference flying wing's right-wing ROM (identified with the default generic follower test
loads, as `flexwing run` does) against the full nonlinear corotational FE (the independent
reference) on held-out follower loads -- elliptic or uniform lift with a distributed pitching
moment plus tip forces, shapes and magnitudes not in the training set -- scaled to tip
deflections of 10-40 % of the wing's span.  Specification: tip deflection, twist and
foreshortening within 2 % up to 30 % and within 5 % at 40 %.

The training loads are a random draw (IdentificationSettings.seed); these tests hold the ROM of
the default draw.  How much the twist errors move with the draw is measured, not tested:
`python benchmarks/rom_vs_fe.py --model --seeds 5`."""

import numpy as np
import pytest

from simulator.model.aircraft import Role
from simulator.rom.validation import compare_static, scale_to_tip_deflection
from simulator.structure.assembly import Constraints
from simulator.structure.stick_model import component_mesh

from .strip_aero import TEST_LOADS, VALIDATION_LOADS, span_load

FRACTIONS = (0.1, 0.2, 0.3, 0.4)
# "uniform lift + tip force and tip torque": a concentrated tip torque twists the wing linearly
# along the span, and four torsion modes carry only ~95 % of that static twist (uniform bar:
# 8/pi^2 (1 + 1/9 + 1/25 + 1/49) = 0.950); the ROM's tip-torque attachment mode
# (IdentificationSettings.n_static_corrections) carries the rest.
ORIGINAL = tuple(VALIDATION_LOADS)[:4]  # the validation loads the settings were chosen on


def _limit(frac: float) -> float:
    return 0.02 if frac <= 0.3 else 0.05


@pytest.fixture(scope="module")
def comparisons(flying_wing, flying_wing_rom):
    """(set, name, fraction) -> StaticComparison, or the RomNonConvergenceError of the ROM solve."""
    from simulator.rom.model import RomNonConvergenceError

    model, stick = flying_wing
    wing = component_mesh(stick, Role.RIGHT_WING)
    fixed = Constraints.clamped(wing, 0).fixed
    comp = model.component(Role.RIGHT_WING)
    chord = np.interp(np.abs(wing.nodes[:, 1]), comp.stations, comp.chord)
    out = {}
    for set_name, loads in (("validation", VALIDATION_LOADS), ("test", TEST_LOADS)):
        for name, kw in loads.items():
            load = span_load(wing, chord=chord, **kw)
            for frac in FRACTIONS:
                try:
                    out[set_name, name, frac] = compare_static(
                        wing, fixed, flying_wing_rom, scale_to_tip_deflection(wing, fixed, load, frac))
                except RomNonConvergenceError as exc:
                    out[set_name, name, frac] = exc
    return out


@pytest.mark.parametrize("name", ORIGINAL)
def test_original_validation_loads_to_specification_at_10_percent(comparisons, name):
    """The four loads the identification settings were chosen on, at 10 % of the span (on the
    calibrated wing about 2.5 g): deflection, twist and foreshortening within 2 %."""
    c = comparisons["validation", name, 0.1]
    assert c.tip_deflection_frac == pytest.approx(0.1, rel=0.01)
    assert np.all(c.rel_error < 0.02), np.round(100 * c.rel_error, 2)


def _failures(comparisons, which, fractions, measures=slice(None)):
    """Cases of set ``which`` at ``fractions`` outside the specification in ``measures`` of
    (deflection, twist, foreshortening), or unsolved."""
    bad = []
    for (set_name, name, frac), c in comparisons.items():
        if set_name != which or frac not in fractions:
            continue
        if isinstance(c, Exception):
            bad.append(f"{name} @ {frac:.0%}: {c}")
        elif np.any(c.rel_error[measures] >= _limit(frac)):
            bad.append(f"{name} @ {frac:.0%}: {np.round(100 * c.rel_error, 2)} %")
    return bad


@pytest.mark.parametrize("which", ["validation", "test"])
def test_validation_and_test_sets_to_20_percent(comparisons, which):
    """Every held-out case of each set (VALIDATION_LOADS, and the frozen TEST_LOADS on which no
    setting was chosen) at 10 and 20 % of the span (on the calibrated wing about 2.5 and 6 g):
    deflection, twist and foreshortening within 2 %."""
    bad = _failures(comparisons, which, (0.1, 0.2))
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("which", ["validation", "test"])
def test_deflection_and_foreshortening_at_30_and_40_percent(comparisons, which):
    """At 30 % (9 g) and 40 % (11 g) of the span: every case solved, tip deflection and
    foreshortening within 2 % and 5 %."""
    bad = _failures(comparisons, which, (0.3, 0.4), measures=[0, 2])
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("which", ["validation", "test"])
def test_validation_and_test_sets_at_30_and_40_percent(comparisons, which):
    """All three measures at 30 % (2 %) and 40 % (5 %) of the span.  Holds for the default draw;
    over five draws the twist meets 2 % to 30 % in every cell, and at 40 % it exceeds 5 % in four
    draws of five, one of them with a case unsolved at a limit point of the ROM's path
    (docs/rom_training.md)."""
    bad = _failures(comparisons, which, (0.3, 0.4))
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("load_factor", [1.0, 2.0])
def test_tangent_frequencies_about_1g_and_2g_within_3_percent_of_fe_tangent_modes(
    flying_wing, flying_wing_rom, load_factor
):
    """Small vibrations about the wing bent by its share of the aircraft's 1 g / 2 g vortex-lattice
    lift (follower loads on both sides): first six ROM tangent frequencies against the FE tangent
    modes about the same state (FE mass on the deformed geometry)."""
    from simulator.aero.air_loads import lift_distribution
    from simulator.rom.validation import compare_tangent_frequencies
    from simulator.structure.inertia import mass_properties

    model, stick = flying_wing
    wing = component_mesh(stick, Role.RIGHT_WING)
    fixed = Constraints.clamped(wing, 0).fixed
    weight = mass_properties(stick.mesh).mass * 9.80665
    lift = lift_distribution(model, stick, load_factor * weight)[stick.component_nodes[Role.RIGHT_WING]]
    lift[0] = 0.0  # the root node is clamped
    fe, rom = compare_tangent_frequencies(wing, fixed, flying_wing_rom, lift)
    np.testing.assert_allclose(rom, fe, rtol=0.03)


def test_tip_torque_attachment_mode_gives_the_fe_linear_tip_twist(flying_wing, flying_wing_rom):
    """Concentrated tip torque, small-load limit.  Reference: the FE linear solution K u = f.

    The tip-torque attachment mode (the static response to a unit tip torque, M-orthogonalised
    against the linear modes) puts K^-1 f in the basis, so the ROM's Galerkin solution
    E1 q = Phi^T f has the FE's tip twist to round-off.  Without it the linear modes carry only
    part of the twist: for a uniform bar four torsion modes give 8/pi^2 (1 + 1/9 + 1/25 + 1/49)
    = 0.950 of it; on this tapered wing, whose Ritz modes also mix flap and torsion, less (0.86
    measured), so more than 3 % missing is asserted.  The attachment coordinate is residual
    flexibility: no nonlinear terms."""
    from simulator.rom.identify import tip_attachment_loads
    from simulator.rom.response import tip_response, wing_axes
    from simulator.structure.statics import StaticLoad, solve_linear_static

    _, stick = flying_wing
    wing = component_mesh(stick, Role.RIGHT_WING)
    fixed = Constraints.clamped(wing, 0).fixed
    axes = wing_axes(wing, fixed)
    rom = flying_wing_rom
    f = 1e-3 * tip_attachment_loads(wing, fixed)[:, 0]  # 1 mN m about the tip's span axis
    fe = solve_linear_static(wing, fixed, StaticLoad(follower=f.reshape(-1, 6)))
    twist_fe = tip_response(axes, fe.displacement, fe.rotation_vector).twist

    def rom_twist(keep):
        q = np.zeros(rom.n_modes)
        q[keep] = np.linalg.solve(rom.E1[np.ix_(keep, keep)], (rom.basis.T @ f)[keep])
        return tip_response(axes, rom.recover(q)[:, :3], rom.rotations(q)).twist

    static = [i for i, lab in enumerate(rom.labels) if lab.startswith("static")]
    assert len(static) == 1
    everything = np.arange(rom.n_modes)
    modes_only = np.array([i for i in everything if i not in static])
    assert rom_twist(everything) == pytest.approx(twist_fe, rel=1e-6)
    assert rom_twist(modes_only) / twist_fe < 0.97
    assert not np.any(rom.E2[static]) and not np.any(rom.E3[static])


def test_twist_beyond_the_training_loads_is_reported_outside_the_envelope(flying_wing, flying_wing_rom):
    """Reference: the range of each coordinate over the training states (the stored envelope).
    The 1 g lift scaled to 20 % of the span plus a nose-up tip torque of growing linear tip twist
    (0.1-0.6 rad, far beyond the training loads' twist): the first converged ROM state outside
    the envelope must make the solve warn, naming a coordinate, instead of returning the state
    silently.  (Scaling the lift alone no longer leaves the envelope: the generic training loads
    reach 55 % of the span, and beyond 40 % the ROM meets a spurious bifurcation first.)"""
    from simulator.aero.air_loads import lift_distribution
    from simulator.rom.envelope import EnvelopePolicy, RomEnvelopeWarning, envelope_excess
    from simulator.rom.identify import tip_attachment_loads
    from simulator.rom.model import RomNonConvergenceError, follower_modal_load
    from simulator.rom.response import tip_response, wing_axes
    from simulator.structure.inertia import mass_properties
    from simulator.structure.statics import StaticLoad, solve_linear_static

    model, stick = flying_wing
    weight = mass_properties(stick.mesh).mass * 9.80665
    lift = lift_distribution(model, stick, weight)[stick.component_nodes[Role.RIGHT_WING]]
    lift[0] = 0.0
    rom = flying_wing_rom
    wing = component_mesh(stick, Role.RIGHT_WING)
    fixed = Constraints.clamped(wing, 0).fixed
    torque = tip_attachment_loads(wing, fixed)[:, 0].reshape(-1, 6)
    lin = solve_linear_static(wing, fixed, StaticLoad(follower=torque))
    twist_per_unit = tip_response(wing_axes(wing, fixed), lin.displacement, lin.rotation_vector).twist
    base = scale_to_tip_deflection(wing, fixed, lift, 0.2, nonlinear=False)
    for twist in (0.1, 0.2, 0.3, 0.4, 0.6):
        load = follower_modal_load(rom, base + torque * twist / twist_per_unit)
        try:
            q = rom.solve_static(load, envelope=EnvelopePolicy.IGNORE).q
        except RomNonConvergenceError:
            continue  # failing clearly is fine; a silent state outside the envelope is not
        if envelope_excess(rom.envelope, rom.labels, q):
            with pytest.warns(RomEnvelopeWarning, match="|".join(rom.labels)):
                rom.solve_static(load)
            return
    pytest.fail("no converged ROM state outside the training envelope up to 0.6 rad of linear tip twist")
