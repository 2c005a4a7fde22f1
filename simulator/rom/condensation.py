"""Implicit condensation: training states whose modal loads are the gradient of an energy.

Dead nodal loads f = K Phi lambda (Phi the bending/torsion basis, K the linear FE stiffness) do
work f . du = lambda^T Phi^T K du = (E1 lambda) . dq in the coordinates of the stiffness
projection q = P_K u, P_K = (Phi^T K Phi)^-1 Phi^T K, E1 = Phi^T K Phi.  The nonlinear FE
equilibrium under f is therefore the stationary point of U_FE(u) - (E1 lambda) . q(u): the state
minimises the FE strain energy over the displacements with its own q (the part outside the
basis, e.g. the axial foreshortening, relaxes freely), and E1 lambda is the gradient of the
condensed energy U_c(q) = min {U_FE(u) : P_K u = q} -- the data of a strain-energy fit
(:mod:`simulator.rom.energy`).  Linear: u = Phi lambda, q = lambda.  With finite rotations the
moment rows of f act on the spins, not on the rotation coordinates of q, so the conjugacy holds
to the order of the rotations times the moment share of the load.  The Galerkin load Phi^T f of a
general load is then the K-projection's (the ROM's linear response is P_K of the FE's), which is
why the conservative ROM uses P_K rather than the mass projection.
"""

from __future__ import annotations

import numpy as np

from .basis import RomBasis
from .loads import node_kinematics


def stiffness_projector(basis: RomBasis, K) -> np.ndarray:
    """P_K = (Phi^T K Phi)^-1 Phi^T K (n, n_dof): u -> q with Galerkin-consistent coordinates."""
    Phi = basis.shapes
    KPhi = np.asarray(K @ Phi)
    return np.linalg.solve(Phi.T @ KPhi, KPhi.T)


def condensation_loads(K, basis: RomBasis, case_loads: np.ndarray, sign_flip: float,
                       rng: np.random.Generator, fixed: np.ndarray) -> np.ndarray:
    """Dead loads K Phi lambda_c (c, n_nodes, 6) of the condensation states.

    lambda_c = E1^-1 Phi^T f_c, the linear Galerkin modal response to the test load f_c
    (case_loads (c, n_nodes, 6), :func:`simulator.rom.identify.generate_load_cases`), so the
    states cover the amplitudes of the test loads; each lambda_cj other than the first flap
    mode's has its sign reversed with probability ``sign_flip``; the static-correction (residual
    flexibility) coordinates are left at zero.  Clamped nodes carry no load."""
    Phi = basis.shapes
    c, n_nodes = case_loads.shape[:2]
    E1 = basis.stiffness
    lam = np.linalg.solve(E1, Phi.T @ case_loads.reshape(c, -1).T).T  # (c, n)
    static = np.array([lab.startswith("static") for lab in basis.labels])
    lead = basis.kinds.index("flap") if "flap" in basis.kinds else 0
    flip = rng.uniform(size=lam.shape) < sign_flip
    flip[:, lead] = False
    lam = np.where(flip, -lam, lam)
    lam[:, static] = 0.0
    f = (np.asarray(K @ (Phi @ lam.T))).T.reshape(c, n_nodes, 6)
    f[:, np.unique(np.asarray(fixed, int) // 6)] = 0.0
    return f


def conjugate_modal_forces(rom, q: np.ndarray, nodal_loads: np.ndarray) -> np.ndarray:
    """Generalised forces (k, n) conjugate to q of dead nodal loads (k, n_dof) at the states
    q (k, n), through the kinematics of ``rom`` (translations u(q), section spins), as
    :func:`simulator.rom.model.conjugate_modal_load` takes them: the modal loads of the
    condensation states for the energy fit, consistent with the load the ROM is then solved
    under (moments work through the spins, not through Phi_r q)."""
    nn = rom.n_nodes
    nodes = np.arange(nn)
    t_map = rom.kinematics.rows((6 * nodes[:, None] + np.arange(3)[None, :]).ravel())
    r_map = rom.kinematics.rows((6 * nodes[:, None] + np.arange(3, 6)[None, :]).ravel())
    out = np.empty((len(q), rom.n_modes))
    for k, (qk, fk) in enumerate(zip(np.asarray(q, float), np.asarray(nodal_loads, float))):
        _, Jt, G = node_kinematics(t_map, r_map, rom.span_axis, qk)
        f = fk.reshape(nn, 6)
        out[k] = Jt.T @ f[:, :3].reshape(-1) + np.einsum("ain,ai->n", G, f[:, 3:])
    return out
