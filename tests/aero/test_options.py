"""Typed options: every choice of simulator.aero is an enum member; strings and other types are
rejected with a TypeError naming the argument and the allowed members."""

import numpy as np
import pytest

from simulator.aero import dlm, dlm_kernel, dlm_weights, gaf, spline, vlm
from simulator.aero.options import (
    KernelApproximation,
    KernelMethod,
    LoadMethod,
    RigidBodyDof,
    Spacing,
    SplineInterpolation,
    SteadyPart,
    Symmetry,
    check_option,
)
from simulator.aero.planform import Planform, build_lattice, rectangular_wing


@pytest.fixture(scope="module")
def small():
    lat = build_lattice(rectangular_wing(2.0, 0.5, 4, 2))
    nodes = np.c_[np.full(5, 0.125), np.linspace(-1.0, 1.0, 5), np.zeros(5)]
    return lat, nodes


def _calls(lat, nodes):
    """(argument name, enum, call with the bad value ``v``) for every typed option."""
    le = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    w = np.ones(lat.n)
    return [
        ("symmetry", Symmetry, lambda v: vlm.normalwash_matrix(lat, symmetry=v)),
        ("symmetry", Symmetry, lambda v: vlm.steady_pressure(lat, w, symmetry=v)),
        ("symmetry", Symmetry, lambda v: vlm.steady_loads(lat, w, symmetry=v)),
        ("symmetry", Symmetry, lambda v: vlm.lift_slope(lat, 0.0, v)),
        ("symmetry", Symmetry, lambda v: dlm.prepare_doublet_lattice(lat, symmetry=v)),
        ("symmetry", Symmetry, lambda v: gaf.modal_gaf(
            lat, [0.1], 0.5, spline.rigid_body_motion(lat, dofs=RigidBodyDof.Z), symmetry=v)),
        ("method", LoadMethod, lambda v: vlm.steady_loads(lat, w, method=v)),
        ("method", KernelMethod, lambda v: dlm.prepare_doublet_lattice(lat, method=v)),
        ("method", KernelMethod, lambda v: dlm.downwash_to_pressure_matrices(
            lat, 0.0, [0.1], 0.5, method=v)),
        ("method", KernelMethod, lambda v: dlm_weights.kernel_weights(
            [1.0], [0.0], [0.1], [True], method=v)),
        ("method", KernelMethod, lambda v: gaf.modal_gaf(
            lat, [0.1], 0.5, spline.rigid_body_motion(lat, dofs=RigidBodyDof.Z), method=v)),
        ("steady", SteadyPart, lambda v: dlm.prepare_doublet_lattice(lat, steady=v)),
        ("approximation", KernelApproximation, lambda v: dlm_kernel.kernel_integrals(
            [0.5], [1.0], v)),
        ("approximation", KernelApproximation, lambda v: dlm_kernel.kernel_functions(
            [0.1], [0.2], 1.0, 0.3, v)),
        ("span_spacing", Spacing, lambda v: Planform(le, [0.3, 0.3], span_spacing=v)),
        ("chord_spacing", Spacing, lambda v: Planform(le, [0.3, 0.3], chord_spacing=v)),
        ("span_spacing", Spacing, lambda v: rectangular_wing(2.0, 0.5, 4, 2, span_spacing=v)),
        ("interpolation", SplineInterpolation, lambda v: spline.beam_spline(lat, nodes, v)),
        ("dofs", RigidBodyDof, lambda v: spline.rigid_body_motion(lat, dofs=v)),
        ("dofs[1]", RigidBodyDof, lambda v: spline.rigid_body_motion(
            lat, dofs=(RigidBodyDof.Z, v))),
    ]


def test_every_option_rejects_strings_and_other_types(small):
    lat, nodes = small
    for name, kind, call in _calls(lat, nodes):
        member = next(iter(kind))
        for bad in (member.value, member.value.upper(), 3, 1.0, object()):
            with pytest.raises(TypeError) as err:
                call(bad)
            msg = str(err.value)
            assert msg.startswith(f"{name} must be one of "), msg
            for m in kind:
                assert f"{kind.__name__}.{m.name}" in msg, msg
        # a member of the wrong enum is the wrong type too
        other = Spacing.COSINE if kind is not Spacing else Symmetry.SYMMETRIC
        with pytest.raises(TypeError, match=name.replace("[", r"\[").replace("]", r"\]")):
            call(other)


def test_configuration_strings_convert_at_the_user_edge():
    assert Symmetry("antisymmetric") is Symmetry.ANTISYMMETRIC
    assert LoadMethod("kutta_joukowski") is LoadMethod.KUTTA_JOUKOWSKI
    with pytest.raises(ValueError):
        KernelMethod("cubic")
    with pytest.raises(TypeError, match=r"KernelMethod\('quartic'\)"):
        check_option("quartic", KernelMethod, "method")    # the error says how to convert
    assert check_option(None, Symmetry, "symmetry", optional=True) is None
    with pytest.raises(TypeError, match="or None"):
        check_option("symmetric", Symmetry, "symmetry", optional=True)
    with pytest.raises(TypeError):
        check_option(None, KernelMethod, "method")


def test_enum_options_select_the_behaviour():
    """The members do what the strings did: cosine spacing clusters the edges, NEAREST
    attaches each box to one node, a single RigidBodyDof gives one mode, image signs."""
    uni = build_lattice(rectangular_wing(2.0, 0.5, 8, 2))
    cos = build_lattice(rectangular_wing(2.0, 0.5, 8, 2, span_spacing=Spacing.COSINE))
    assert cos.span_width.min() < 0.6 * uni.span_width.min() < cos.span_width.max()
    assert np.isclose(cos.span_width.sum(), uni.span_width.sum())
    nodes = np.c_[np.full(5, 0.125), np.linspace(-1.0, 1.0, 5), np.zeros(5)]
    near = spline.beam_spline(uni, nodes, SplineInterpolation.NEAREST)
    assert np.all(near.node_index[:, 0] == near.node_index[:, 1])
    assert spline.rigid_body_motion(uni, dofs=RigidBodyDof.PITCH).n_modes == 1
    assert Symmetry.SYMMETRIC.image_sign == 1.0 and Symmetry.ANTISYMMETRIC.image_sign == -1.0
    assert [d.index for d in RigidBodyDof] == list(range(6))
    with pytest.raises(ValueError, match="at least one"):
        spline.rigid_body_motion(uni, dofs=())
