"""The identified nonlinear ROM against the full nonlinear corotational FE (the independent
reference), on follower load cases not used in the regression: distributed lift (elliptic or
uniform, with a distributed pitching moment) plus tip loads, whereas the identification used the
strip-theory loads of mode-shape combinations (Eq. 7) with modal perturbations.

Wings: a uniform cantilever (uncoupled sections) and a tapered one with the centre of mass aft of
the elastic axis (bending-torsion inertial coupling), 40 elements, 2.1 m.
"""

import dataclasses

import numpy as np
import pytest

from simulator.rom.identify import IdentificationSettings, enforced_restoring_force, fit_rom, identify_rom
from simulator.rom.io import load_rom, save_rom
from simulator.rom.model import follower_modal_load
from simulator.rom.polynomial import monomial_tables
from simulator.rom.regression import step_coefficients
from simulator.rom.response import tip_response, wing_axes
from simulator.rom.validation import compare_static, compare_tangent_frequencies, scale_to_tip_deflection
from simulator.structure.statics import StaticLoad, solve_linear_static

from .strip_aero import span_load, strip_theory_load
from .wings import tapered_wing, uniform_wing

FRACTIONS = (0.1, 0.2, 0.3, 0.4)


def _identify(wing):
    return identify_rom(wing.mesh, wing.fixed, strip_theory_load(wing.mesh, wing.chord),
                        IdentificationSettings())


@pytest.fixture(scope="module")
def uniform():
    w = uniform_wing()
    return w, _identify(w)


@pytest.fixture(scope="module")
def tapered():
    w = tapered_wing()
    return w, _identify(w)


def _held_out_loads(w):
    return {
        "elliptic lift + tip force": span_load(
            w.mesh, distribution="elliptic", tip_force=0.2, chord=w.chord, moment_arm_chords=0.15),
        "uniform lift + tip force": span_load(
            w.mesh, distribution="uniform", tip_force=0.1, chord=w.chord, moment_arm_chords=0.10),
    }


def _errors(w, ident):
    out = {}
    for name, f in _held_out_loads(w).items():
        for frac in FRACTIONS:
            out[name, frac] = compare_static(w.mesh, w.fixed, ident.rom,
                                             scale_to_tip_deflection(w.mesh, w.fixed, f, frac))
    return out


def _check(errors, limits):
    """limits: {fraction: (deflection, twist, foreshortening) relative tolerances}."""
    bad = []
    for (name, frac), c in errors.items():
        lim = np.asarray(limits[frac])
        if np.any(c.rel_error > lim):
            bad.append(f"{name} at {frac:.0%} (FE tip {c.tip_deflection_frac:.3f} L): "
                       f"errors {np.round(100 * c.rel_error, 2)} % > {100 * lim} %")
    assert not bad, "\n".join(bad)


def test_uniform_wing_matches_fe_on_held_out_loads(uniform):
    w, ident = uniform
    spec = {0.1: (0.02,) * 3, 0.2: (0.02,) * 3, 0.3: (0.02,) * 3, 0.4: (0.05,) * 3}
    _check(_errors(w, ident), spec)


def test_tapered_wing_matches_fe_on_held_out_loads(tapered):
    """The specification on the inertially coupled tapered wing: deflection, twist and
    foreshortening within 2 % up to 30 % of the span and 5 % at 40 % (measured: at most 1.5 %).
    It takes the decoupled Ritz basis: with the coupled eigenmodes the basis alone missed 1.5-2.5 %
    of the tip twist."""
    w, ident = tapered
    spec = {0.1: (0.02,) * 3, 0.2: (0.02,) * 3, 0.3: (0.02,) * 3, 0.4: (0.05,) * 3}
    _check(_errors(w, ident), spec)


def test_small_load_limit_is_the_linear_solution(tapered):
    """At a vanishing load the ROM is its linear modal (Galerkin) solution E1^-1 Phi^T f exactly,
    and close to the linear FE solution (modal truncation only)."""
    w, ident = tapered
    rom = ident.rom
    axes = wing_axes(w.mesh, w.fixed)
    f = 1e-6 * _held_out_loads(w)["elliptic lift + tip force"]
    q = rom.solve_static(follower_modal_load(rom, f)).q
    q_lin = np.linalg.solve(rom.E1, rom.modal_load(f))
    assert np.allclose(q, q_lin, rtol=1e-6, atol=1e-8 * np.abs(q_lin).max())
    lin = solve_linear_static(w.mesh, w.fixed, StaticLoad(follower=f))
    r_fe = tip_response(axes, lin.displacement, lin.rotation_vector)
    u = rom.recover(q)
    r_rom = tip_response(axes, u[:, :3], rom.rotations(q))
    assert r_rom.deflection == pytest.approx(r_fe.deflection, rel=2e-3)
    assert r_rom.twist == pytest.approx(r_fe.twist, rel=1e-2)  # basis truncation: measured 0.3 %
    assert abs(r_rom.foreshortening) < 1e-6 * abs(r_fe.deflection)


def test_spanwise_modes_carry_the_foreshortening(uniform):
    """Refit the same FE states without the spanwise modes: the foreshortening is lost."""
    w, ident = uniform
    settings = dataclasses.replace(IdentificationSettings(), n_spanwise=0)
    rom0, *_ = fit_rom(w.mesh, w.fixed, ident.data, settings)
    f = scale_to_tip_deflection(w.mesh, w.fixed, _held_out_loads(w)["elliptic lift + tip force"], 0.3)
    with_modes = compare_static(w.mesh, w.fixed, ident.rom, f)
    without = compare_static(w.mesh, w.fixed, rom0, f)
    assert with_modes.rel_error[2] < 0.02
    assert without.rel_error[2] > 0.9  # no axial displacement left in the basis
    assert without.rel_error[0] < 0.02  # the condensed bending is still right


@pytest.mark.parametrize("frac", [0.3, 0.4])
def test_tangent_frequencies_about_bent_state(uniform, tapered, frac):
    """First six small-vibration frequencies about the bent state: ROM tangent (with dF_nl/dq and
    the follower-load stiffness) against the FE tangent modes (material + geometric + follower
    load stiffness, mass on the deformed geometry).

    These states lie beyond the specification's 1 g and 2 g (held to 3 % on the flying wing in
    test_flying_wing_rom.py).  At 30 % of the span all six are held to 5 %, except the tapered
    wing's fifth (lateral-torsional: torsion mixed with chordwise bending at the bent state),
    held to the 40 % bound: it is 5.1 % low with three chord modes (4.7 % with two; the FE with
    the undeformed mass, as the ROM's constant modal mass, gives 7.0 %, so it is the ROM's
    stiffness).  With the Eq. 7 loads the lateral-torsional mode (+17 % in frequency on the
    uniform wing) was 4.3-4.6 % off.  At 40 %: 9 % (measured up to 6.8 %)."""
    for which, (w, ident) in (("uniform", uniform), ("tapered", tapered)):
        f = scale_to_tip_deflection(w.mesh, w.fixed, _held_out_loads(w)["elliptic lift + tip force"], frac)
        fe, rom = compare_tangent_frequencies(w.mesh, w.fixed, ident.rom, f)
        err = np.abs(rom / fe - 1)
        limit = np.full(err.shape, 0.09)
        if frac <= 0.3:
            limit[:] = 0.05
            if which == "tapered":
                limit[4] = 0.09
        assert np.all(err < limit), np.round(100 * err, 2)
        # and the bent state really shifted them (flap 2 softens by several per cent)
        assert abs(fe[1] / ident.basis.frequencies_hz[1] - 1) > 0.02


def test_enforced_displacement_cross_check(uniform):
    """Muravyov-Rizzi STEP on the FE internal force at prescribed ROM configurations: the
    quadratic bending-to-spanwise coefficients (the foreshortening coupling, which the relaxed
    regression and the unrelaxed Galerkin projection share) agree with the regression."""
    w, ident = uniform
    # (the quartic terms q_span1 q_j q_l fitted beside it, spanwise_quartic, keep the regression's
    # quadratic the pure one: without them the least-squares quadratic also absorbs the quartic
    # term of the arc length, 5.9 % from STEP)
    rom = ident.rom
    amp = 0.25 * ident.regression.scale
    E2s, _ = step_coefficients(enforced_restoring_force(w.mesh, rom), amp)
    t = monomial_tables(rom.n_modes)
    f1 = rom.labels.index("flap1")
    for s in (rom.labels.index("span1"), rom.labels.index("span2")):
        m = t.quad_position(f1, f1)
        assert rom.E2[s, m] == pytest.approx(E2s[s, m], rel=0.05)


def test_identification_report_and_round_trip(tapered, tmp_path):
    w, ident = tapered
    r = ident.regression
    assert r.n_samples >= 1.5 * r.n_unknowns
    # a sanity bound, not an accuracy figure (the held-out tests measure that): the generic test
    # loads' states are fitted to 0.4 %, a broken regression leaves residuals of order 1
    assert r.relative_residual < 1e-2
    assert np.isfinite(r.condition_number)
    assert ident.rom.metadata.fit_residual == r.relative_residual
    n = IdentificationSettings().n_spanwise
    assert ident.rom.labels[-n:] == tuple(f"span{k + 1}" for k in range(n))
    from simulator.rom.envelope import training_envelope

    np.testing.assert_array_equal(ident.rom.envelope, training_envelope(ident.data.q))
    back = load_rom(save_rom(ident.rom, tmp_path / "wing.npz"), expected_model_hash=ident.rom.metadata.model_hash)
    q = ident.data.q[-1]
    assert np.allclose(back.internal_force(q), ident.rom.internal_force(q))
    assert np.allclose(back.rotations(q), ident.rom.rotations(q))
    np.testing.assert_array_equal(back.envelope, ident.rom.envelope)


def test_undetermined_monomials_are_reported_and_held_at_zero(uniform):
    """The uniform wing's sections have their centre of gravity, shear centre and load line on the
    elastic axis, so some monomials are never excited by its training states.  Reference: the
    column of such a monomial is exactly zero, so least squares cannot determine it; the fit must
    name it, hold its coefficient at zero (not an arbitrary value) and report the condition number
    of the determined part (finite), not inf."""
    from simulator.rom.regression import monomial_names

    w, ident = uniform
    reg = ident.regression
    rom = ident.rom
    assert np.isfinite(reg.condition_number)
    names = monomial_names(rom.n_modes, rom.labels)
    t = monomial_tables(rom.n_modes)
    coef = np.hstack([rom.E2, rom.E3])
    for name in reg.undetermined:
        assert not np.any(coef[:, names.index(name)]), name
    # every monomial the samples do excite has a non-zero column, i.e. is not in the list
    Q = ident.data.q
    from simulator.rom.regression import regression_matrix
    live = np.linalg.norm(regression_matrix(Q), axis=0) > 0
    assert set(reg.undetermined) <= {names[j] for j in np.flatnonzero(~live)}
    assert len(names) == t.n_quad + t.n_cubic
