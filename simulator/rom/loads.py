"""Generalised (modal) loads of nodal loads on a :class:`~simulator.rom.model.NonlinearROM`.

* :func:`follower_modal_load` -- Phi^T f of follower and dead nodal loads with the analytic load
  stiffness (through the nonlinear expansion's Jacobian when the ROM has one); for a
  conservative ROM it is :func:`conjugate_modal_load`;
* :func:`conjugate_modal_load` -- the virtual work of the loads through the ROM's kinematics:
  translations through u(q), moments through the section spins;
* :func:`node_kinematics` -- rotations, translation and spin Jacobians of a set of nodes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

from .polynomial import ModalPolynomial
from .rotations import inextensible_rotation, rotation_matrix, skew, tangent_operator

if TYPE_CHECKING:
    from .model import NonlinearROM


def follower_modal_load(
    rom: NonlinearROM,
    follower: np.ndarray | None = None,
    dead: np.ndarray | None = None,
) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Modal load of nodal follower and dead loads, with its analytic Jacobian.

    follower : (n_nodes, 6)  forces [N] and moments [N m] in the undeformed global frame; at a
               deformed state each node's pair is rotated by the node's rotation R_i(q)
               (:meth:`NonlinearROM.rotations`, the same convention as the FE statics)
    dead     : (n_nodes, 6)  fixed-direction loads, global frame
    Returns q -> (F (n,), dF/dq (n, n)) with F = Phi^T [R f_follower + f_dead], or J(q)^T [...]
    with J = Phi + dX/dq for a ROM with a nonlinear displacement expansion X (the virtual work
    of the loads through the displacement map of the ROM).  For a conservative ROM the loads'
    virtual work is taken through its kinematics exactly: :func:`conjugate_modal_load`.
    """
    if rom.is_conservative:
        return conjugate_modal_load(rom, follower, dead)
    nn = rom.n_nodes
    Phi = rom.basis
    Phi_blocks = Phi.reshape(nn, 6, -1)  # (nn, 6, n)
    dead_full = np.zeros(6 * nn) if dead is None else np.asarray(dead, float).reshape(-1)
    F_dead = Phi.T @ dead_full
    # with a nonlinear expansion u(q) = Phi q + X2 m2 + X3 m3 the loads work through its
    # Jacobian J(q) = Phi + dX/dq: F = J^T f, e.g. a follower lift tilted inboard by the bending
    # slope does work on the foreshortening carried by X
    xmap = (ModalPolynomial(np.zeros_like(Phi), rom.expansion2, rom.expansion3)
            if rom.has_expansion else None)
    if follower is None:
        zero = np.zeros((rom.n_modes, rom.n_modes))
        if xmap is None:
            return lambda q: (F_dead, zero)
        return lambda q: tuple(a + b for a, b in zip((F_dead, zero), xmap.transpose_product(q, dead_full)))
    f0 = np.asarray(follower, float).reshape(nn, 2, 3)
    active = np.flatnonzero(np.abs(f0).sum(axis=(1, 2)) > 0)
    f0a = f0[active]
    na = len(active)
    Pflat = Phi_blocks[active].reshape(na * 6, -1)  # (6 na, n) force / moment rows of Phi
    act_rows = (6 * active[:, None] + np.arange(6)[None, :]).ravel()
    rot_rows = (6 * active[:, None] + np.arange(3, 6)[None, :]).ravel()
    theta_map = rom.kinematics.rows(rot_rows)  # rotation vectors of the loaded nodes
    axis = None if rom.span_axis is None else rom.span_axis[active]

    def rotated(q, jacobian):
        th, dth = theta_map.force_and_tangent(np.asarray(q, float))
        theta = th.reshape(na, 3)
        if axis is None:
            R = rotation_matrix(theta)
            T = tangent_operator(theta) if jacobian else None
        else:
            R, T = inextensible_rotation(theta, axis, jacobian=True) if jacobian else (
                inextensible_rotation(theta, axis), None)
        fr = np.einsum("aij,akj->aki", R, f0a)  # (na, 2, 3) rotated force and moment
        return fr, T, dth

    def full_load(fr):
        f = dead_full.copy()
        f[act_rows] += fr.reshape(-1)
        return f

    def value(q):
        fr, _, _ = rotated(q, False)
        F = F_dead + Pflat.T @ fr.reshape(-1)
        return F if xmap is None else F + xmap.transpose_product(q, full_load(fr))[0]

    def fn(q):
        fr, T, dth = rotated(q, True)
        F = F_dead + Pflat.T @ fr.reshape(-1)
        # d(R f) = -[R f]x T dtheta (T: spin per rotation-vector change), dtheta = (dtheta/dq) dq
        G = np.einsum("aij,ajn->ain", T, dth.reshape(na, 3, -1))  # spin per dq, (na, 3, n)
        dfr = -np.einsum("akij,ajn->akin", skew(fr), G).reshape(na * 6, -1)  # (6 na, n)
        J = Pflat.T @ dfr
        if xmap is not None:
            Fx, Jx = xmap.transpose_product(q, full_load(fr))
            F, J = F + Fx, J + Jx + xmap.tangent(q)[act_rows].T @ dfr
        return F, J

    fn.value = value
    return fn


def node_kinematics(t_map: ModalPolynomial, r_map: ModalPolynomial, axis: np.ndarray | None,
                    q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotations R (na, 3, 3), translation Jacobian J_t (3 na, n) and spin Jacobian G (na, 3, n)
    of na nodes at q, from the ROM's translation rows ``t_map`` and rotation rows ``r_map``
    (:attr:`NonlinearROM.kinematics` restricted to the nodes) and their span axes (None: exp)."""
    q = np.asarray(q, float)
    th, dth = r_map.force_and_tangent(q)
    theta = th.reshape(-1, 3)
    if axis is None:
        R, W = rotation_matrix(theta), tangent_operator(theta)
    else:
        R, W = inextensible_rotation(theta, axis, jacobian=True)
    G = np.einsum("aij,ajn->ain", W, dth.reshape(theta.shape[0], 3, -1))
    return R, t_map.tangent(q), G


def conjugate_modal_load(
    rom: NonlinearROM,
    follower: np.ndarray | None = None,
    dead: np.ndarray | None = None,
    step: float = 1e-7,
) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Generalised force conjugate to q of nodal follower and dead loads (see
    :func:`follower_modal_load` for the arguments), through the ROM's own kinematics:

        F(q) = sum_nodes  J_t(q)^T f_i(q) + G_i(q)^T m_i(q)

    J_t = d u_t / dq (the translation rows of Phi + dX/dq) and G_i = W_i d theta_i / dq the spatial
    spin of node i per dq (W of :func:`simulator.rom.rotations.inextensible_rotation`, or the
    exponential map's tangent), so that F . dq is the virtual work of the loads: a nodal moment
    works through the spin of the section, not through the rotation coordinates Phi_r q.  This
    is the load of the condensed strain energy (:mod:`simulator.rom.condensation`).  Returns
    q -> (F, dF/dq) with dF/dq by central differences (relative step ``step``)."""
    nn = rom.n_nodes
    fol = np.zeros((nn, 6)) if follower is None else np.asarray(follower, float).reshape(nn, 6)
    ded = np.zeros((nn, 6)) if dead is None else np.asarray(dead, float).reshape(nn, 6)
    active = np.flatnonzero(np.abs(fol).sum(axis=1) + np.abs(ded).sum(axis=1) > 0)
    na = len(active)
    kin = rom.kinematics
    t_rows = (6 * active[:, None] + np.arange(3)[None, :]).ravel()
    r_rows = (6 * active[:, None] + np.arange(3, 6)[None, :]).ravel()
    t_map, r_map = kin.rows(t_rows), kin.rows(r_rows)
    axis = None if rom.span_axis is None else rom.span_axis[active]
    f_fol = fol[active].reshape(na, 2, 3)
    f_ded = ded[active].reshape(na, 2, 3)

    def value(q):
        R, Jt, G = node_kinematics(t_map, r_map, axis, q)
        f = np.einsum("aij,akj->aki", R, f_fol) + f_ded  # (na, 2, 3) force and moment
        return Jt.T @ f[:, 0].reshape(-1) + np.einsum("ain,ai->n", G, f[:, 1])

    def fn(q):
        q = np.asarray(q, float)
        h = step * max(1.0, float(np.abs(q).max()))
        J = np.empty((q.size, q.size))
        for k in range(q.size):
            dq = np.zeros(q.size)
            dq[k] = h
            J[:, k] = (value(q + dq) - value(q - dq)) / (2 * h)
        return value(q), J

    fn.value = value
    return fn
