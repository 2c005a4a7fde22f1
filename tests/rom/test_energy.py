"""The conservative (strain-energy) ROM: E2, E3 derived from an energy polynomial
(simulator.rom.energy, seed paper Eq. 2 with the symmetries of a potential).

References: the defining properties of a potential force -- a symmetric tangent (Schwarz), zero
work around every closed loop (Stokes), gradient = force (finite differences of the energy, whose
error is O(h^2)) -- and, for the identification, the polynomial the synthetic data were made from.
"""

import math

import numpy as np
import pytest

from simulator.rom.energy import (
    energy_monomial_mask,
    fit_strain_energy,
    force_coefficients,
    n_quartic,
    strain_energy_value,
)
from simulator.rom.model import NonlinearROM, RomMetadata, potential_asymmetry
from simulator.rom.polynomial import ModalPolynomial, monomial_tables


def _random_energy(n, seed, mask=None):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=monomial_tables(n).n_cubic + n_quartic(n))
    if mask is not None:
        a = a * mask
    A = rng.normal(size=(n, n))
    E1 = A @ A.T + n * np.eye(n)  # symmetric positive definite
    return E1, a


def _rom(E1, E2, E3, conservative):
    n = E1.shape[0]
    basis = np.zeros((6 * n, n))
    basis[np.arange(n) * 6 + 2, np.arange(n)] = 1.0  # any basis: the force does not use it
    return NonlinearROM.build(basis, basis.T.copy(), np.eye(n), E1, E2, E3, np.zeros(0, int),
                              np.zeros((n, 3)), RomMetadata(conservative=conservative))


def loop_work(force, centre, a, b, n_points=32):
    """(work of ``force`` around the ellipse q(t) = centre + a cos t + b sin t, and the integral
    of |F . dq| along it).  The integrand of a cubic force is a trigonometric polynomial of degree
    4 in t, so the trapezoidal rule with 32 points is exact to rounding."""
    t = 2 * np.pi * np.arange(n_points) / n_points
    dq = -np.outer(np.sin(t), a) + np.outer(np.cos(t), b)
    p = [force(centre + a * np.cos(s) + b * np.sin(s)) @ d for s, d in zip(t, dq)]
    h = 2 * np.pi / n_points
    return float(np.sum(p) * h), float(np.sum(np.abs(p)) * h)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_energy_polynomial_force_is_a_gradient(seed):
    """Random energy polynomial of 5 coordinates: the tangent of its force is symmetric to
    rounding, the full tensors are symmetric in all indices, the energy's finite-difference
    gradient is the force (central differences, h = 1e-5: error O(h^2 |U'''|) ~ 1e-9), and
    NonlinearROM.strain_energy equals the direct evaluation of the polynomial."""
    n = 5
    E1, a = _random_energy(n, seed)
    E2, E3 = force_coefficients(a, n)
    assert potential_asymmetry(E1, E2, E3) < 1e-14
    rom = _rom(E1, E2, E3, conservative=True)
    q = np.random.default_rng(seed + 10).normal(size=n) * 0.5
    T = rom.tangent(q)
    assert np.abs(T - T.T).max() <= 1e-13 * np.abs(T).max()
    h = 1e-5
    grad = np.array([(rom.strain_energy(q + h * e) - rom.strain_energy(q - h * e)) / (2 * h)
                     for e in np.eye(n)])
    np.testing.assert_allclose(grad, rom.internal_force(q), rtol=0, atol=1e-8 * np.abs(grad).max())
    assert rom.strain_energy(q) == pytest.approx(float(strain_energy_value(E1, a, q)), rel=1e-13)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_work_around_closed_loops_is_zero_for_the_energy_and_not_for_a_general_cubic(seed):
    """Work of the internal force around random closed loops: zero to rounding (< 1e-12 of the
    work done along the loop) for the energy-derived force; a general cubic force with the same
    E1 (random E2, E3, as a regression can give) does work of order 1 relative -- the check can fail."""
    n = 5
    rng = np.random.default_rng(100 + seed)
    E1, a = _random_energy(n, seed)
    E2, E3 = force_coefficients(a, n)
    conservative = ModalPolynomial(E1, E2, E3)
    general = ModalPolynomial(E1, rng.normal(size=E2.shape), rng.normal(size=E3.shape))
    centre, u, v = rng.normal(size=(3, n))
    w, total = loop_work(conservative.force, centre, u, v)
    assert abs(w) < 1e-12 * total
    w, total = loop_work(general.force, centre, u, v)
    assert abs(w) > 1e-3 * total


def test_strain_energy_of_a_non_conservative_rom_is_refused():
    """A ROM whose metadata does not say conservative has no strain energy (ValueError naming
    why); a force that is not a gradient cannot be flagged conservative."""
    n = 4
    E1, a = _random_energy(n, 0)
    E2, E3 = force_coefficients(a, n)
    rng = np.random.default_rng(0)
    rom = _rom(E1, E2, E3, conservative=False)
    assert not rom.is_conservative
    with pytest.raises(ValueError, match="not conservative"):
        rom.strain_energy(np.zeros(n))
    with pytest.raises(ValueError, match="not the derivatives of a strain energy"):
        _rom(E1, rng.normal(size=E2.shape), E3, conservative=True)


def test_fit_recovers_the_energy_the_samples_were_made_from():
    """Synthetic samples of a known energy (3 bending, 1 spanwise, 1 residual coordinate, with
    the monomials of energy_monomial_mask): the fit returns that energy to rounding."""
    n = 5
    mask = energy_monomial_mask(n, spanwise=[3], linear_only=[4])
    E1, a = _random_energy(n, 3, mask)
    poly = ModalPolynomial(E1, *force_coefficients(a, n))
    Q = np.random.default_rng(4).normal(size=(300, n)) * np.array([1.0, 0.5, 0.2, 0.01, 0.1])
    B = poly.nonlinear_force(Q)
    fit = fit_strain_energy(Q, B, E1, include=mask, equations=[0, 1, 2, 3], tikhonov=0.0)
    assert fit.relative_residual < 1e-10
    np.testing.assert_allclose(fit.energy, a, rtol=0, atol=1e-9 * np.abs(a).max())


def test_the_conservative_flag_is_saved_and_a_version_3_file_reads_as_non_conservative(tmp_path):
    """save_rom / load_rom keep the flag (format version 4); a version-3 file, which predates
    the flag (regression ROMs only), is read as non-conservative."""
    import json

    from simulator.rom.io import FORMAT_VERSION, _content_hash, load_rom, save_rom

    n = 4
    E1, a = _random_energy(n, 1)
    rom = _rom(E1, *force_coefficients(a, n), conservative=True)
    back = load_rom(save_rom(rom, tmp_path / "c.npz"))
    assert FORMAT_VERSION == 4 and back.is_conservative
    q = np.full(n, 0.3)
    assert back.strain_energy(q) == rom.strain_energy(q)
    # the same file as version 3 wrote it: no flag in the metadata
    data = dict(np.load(tmp_path / "c.npz"))
    meta = json.loads(str(data["metadata"]))
    del meta["conservative"]
    data["metadata"] = np.array(json.dumps(meta, sort_keys=True))
    data["format_version"] = np.array(3)
    arrays = {k: data[k] for k in data if k not in ("metadata", "format_version", "model_hash",
                                                     "identification_key", "content_hash")}
    data["content_hash"] = np.array(_content_hash(arrays, str(data["metadata"]), ""))
    np.savez(tmp_path / "v3.npz", **data)
    old = load_rom(tmp_path / "v3.npz")
    assert not old.is_conservative
    np.testing.assert_array_equal(old.E3, rom.E3)


# ---- the conservative ROM of the tapered test wing --------------------------------------------
@pytest.fixture(scope="module")
def tapered_conservative():
    """(wing, Identification) of the conservative ROM of the tapered test wing (tests/rom/wings.py)
    with its strip-theory test loads of Eq. 7 (``load_family="aero"``, on which the implicit
    condensation design was measured: with the generic loads its static solve meets a spurious
    limit point at 10 % of the span): ``conservative_settings`` with the 15 deg twist envelope."""
    from simulator.rom.identify import identify_rom

    from .strip_aero import strip_theory_load
    from .wings import tapered_wing

    w = tapered_wing()
    return w, identify_rom(w.mesh, w.fixed, strip_theory_load(w.mesh, w.chord), _tapered_settings())


def _tapered_settings(**changes):
    from simulator.rom.settings import conservative_settings

    return conservative_settings(envelope_twist=math.radians(15.0), **changes)


@pytest.fixture(scope="module")
def tapered_strain2(tapered_conservative):
    """(wing, Identification) of the same FE states refitted with the second-order strain form
    of the energy (``energy_form="strain2"``, simulator.rom.energy_sos)."""
    import dataclasses

    from simulator.rom.identify import fit_rom
    from simulator.rom.settings import EnergyForm

    w, ident = tapered_conservative
    rom, basis, reg, data = fit_rom(w.mesh, w.fixed, ident.data, _tapered_settings(energy_form=EnergyForm.STRAIN2))
    return w, dataclasses.replace(ident, rom=rom, basis=basis, regression=reg, data=data)


@pytest.mark.parametrize("form", ["tapered_conservative", "tapered_strain2"])
def test_identified_rom_is_conservative(form, request):
    """The identified ROM says it is conservative; about training states its tangent is
    symmetric to rounding, the energy's finite-difference gradient is the internal force, and
    the work around closed loops through the training states is zero to rounding (with either
    energy form)."""
    _, ident = request.getfixturevalue(form)
    rom = ident.rom
    assert rom.is_conservative
    Q = ident.data.q
    scale = np.abs(Q).max(axis=0)
    rng = np.random.default_rng(0)
    for k in range(0, len(Q), max(1, len(Q) // 6)):
        q = Q[k]
        T = rom.tangent(q)
        assert np.abs(T - T.T).max() <= 1e-12 * np.abs(T).max()
        h = 1e-6 * np.maximum(scale, 1e-12)
        grad = np.array([(rom.strain_energy(q + h[j] * e) - rom.strain_energy(q - h[j] * e)) / (2 * h[j])
                         for j, e in enumerate(np.eye(rom.n_modes))])
        F = rom.internal_force(q)
        # central differences: truncation ~h^2 (1e-12 relative) plus the rounding of the
        # energy, eps |U| / h_j, which is large for the stiff static-correction coordinate
        rounding = 16 * np.finfo(float).eps * abs(rom.strain_energy(q)) / h
        np.testing.assert_array_less(np.abs(grad - F), 1e-6 * np.abs(F).max() + rounding)
        w, total = loop_work(rom.internal_force, q, 0.3 * scale * rng.uniform(-1, 1, q.size),
                             0.3 * scale * rng.uniform(-1, 1, q.size))
        assert abs(w) < 1e-10 * total


def test_conjugate_modal_load_is_the_virtual_work_of_the_loads(tapered_conservative):
    """Reference: the virtual work of nodal dead loads through the ROM's kinematics, evaluated
    by finite differences -- forces f . du_t (u_t(q) the recovered translations) and moments
    m . omega, omega the spatial spin vee(log(R(q + dq) R(q)^T)) of each section.  Central
    differences, step 1e-6 of the state: agreement to 1e-6 relative."""
    from simulator.rom.loads import conjugate_modal_load
    from simulator.rom.rotations import rotation_vector

    w, ident = tapered_conservative
    rom = ident.rom
    q = ident.data.q[len(ident.data.q) // 2]
    rng = np.random.default_rng(1)
    f = rng.normal(size=(rom.n_nodes, 6))
    f[0] = 0.0
    F = conjugate_modal_load(rom, dead=f)(q)[0]
    h = 1e-6 * max(1.0, float(np.abs(q).max()))
    R0 = rom.rotations(q)
    ref = np.empty(rom.n_modes)
    for k in range(rom.n_modes):
        dq = np.zeros(rom.n_modes)
        dq[k] = h
        du = (rom.recover(q + dq)[:, :3] - rom.recover(q - dq)[:, :3]) / (2 * h)
        spin = (rotation_vector(rom.rotations(q + dq) @ np.swapaxes(R0, 1, 2))
                - rotation_vector(rom.rotations(q - dq) @ np.swapaxes(R0, 1, 2))) / (2 * h)
        ref[k] = np.sum(f[:, :3] * du) + np.sum(f[:, 3:] * spin)
    np.testing.assert_allclose(F, ref, rtol=0, atol=1e-6 * np.abs(ref).max())


def _held_out_errors(w, rom, names, fraction):
    from simulator.rom.validation import compare_static, scale_to_tip_deflection

    from .strip_aero import VALIDATION_LOADS, span_load

    out = {}
    for name in names:
        load = span_load(w.mesh, chord=w.chord, **VALIDATION_LOADS[name])
        out[name] = compare_static(w.mesh, w.fixed, rom, scale_to_tip_deflection(w.mesh, w.fixed, load, fraction))
    return out


ORIGINAL = ("elliptic lift + tip force", "uniform lift + tip force")


@pytest.mark.parametrize("form", ["tapered_conservative", "tapered_strain2"])
def test_held_out_tip_deflection_at_10_percent_within_2_percent(form, request):
    """Reference: the FE static solution under the same follower loads (two held-out validation
    loads scaled by the FE to 10 % tip deflection).  Specification 2 % on the tip deflection."""
    w, ident = request.getfixturevalue(form)
    for name, c in _held_out_errors(w, ident.rom, ORIGINAL, 0.1).items():
        assert c.rel_error[0] < 0.02, (name, np.round(100 * c.rel_error, 2))


@pytest.mark.xfail(strict=True, reason="known shortfall: the conservative ROM's tip twist is 5-7 % "
                   "off at 10 % tip deflection (benchmarks/rom_vs_fe.py --conservative --seeds 5)")
def test_held_out_twist_and_foreshortening_at_10_percent_within_2_percent(tapered_conservative):
    """As above, all three tip measures to the 2 % specification."""
    w, ident = tapered_conservative
    bad = {name: np.round(100 * c.rel_error, 2)
           for name, c in _held_out_errors(w, ident.rom, ORIGINAL, 0.1).items() if np.any(c.rel_error >= 0.02)}
    assert not bad, bad


@pytest.mark.parametrize("field, value", [("condensation_sign_flip", 1.5), ("condensation_sign_flip", -0.1),
                                          ("condensation_scale", 0.0)])
def test_bad_condensation_settings_are_refused(field, value):
    """Out-of-range condensation settings: a ValueError naming the field and its range."""
    from simulator.rom.identify import IdentificationSettings

    with pytest.raises(ValueError, match=field):
        IdentificationSettings(**{field: value})
