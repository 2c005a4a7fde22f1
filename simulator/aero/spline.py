"""Beam spline: boxes carried by a beam reference line on rigid arms; box motions, downwash.

Structure side
--------------
Beam nodes (m, 3) [m] along a reference line (polyline, in order), 6 DOF per node in the global
frame, node-major ``(ux, uy, uz, rx, ry, rz)`` (DOF ``6 i + k``, as
:mod:`simulator.structure.assembly`); rotations are small rotation vectors [rad].

Attachment
----------
Each box is attached, through its doublet (quarter-chord) point, to the point ``a`` of the
reference line nearest to it in the y-z plane (a streamwise strip moves with the beam section
at its span station, see :func:`simulator.aero.planform.attach_to_polyline`).  The section
motion at ``a`` is

* ``SplineInterpolation.LINEAR``: interpolated linearly between the two neighbouring nodes,
  ``u_a = (1-t) u_A + t u_B``, ``theta_a = (1-t) theta_A + t theta_B``;
* ``SplineInterpolation.NEAREST``: that of the nearest node (``a`` is then the node itself).

and every point p of the box moves rigidly with it: ``u(p) = u_a + theta_a x (p - a)``.  Both
reproduce rigid-body motion exactly.

Downwash and loads (Nastran conventions; k = omega c_ref / (2 U))
------------------------------------------------------------------
For the harmonic motion ``u(x, t) = Re(u e^{i omega t})`` the downwash at the collocation point
(the onset normal flow, along the box normal, / U, see :mod:`simulator.aero.dlm`) is::

    w_j = -( n_j . du/dx + i (2 k / c_ref) n_j . u(p_j) ),   du/dx = theta_a x e_x

(the brief's ``n . du/dx + i k/(c_ref/2) n . u`` with the sign that makes ``w`` the local
angle of attack: a nose-up rotation ``theta_y > 0`` of a flat box gives ``w = +theta_y``, an
upward velocity gives ``w < 0``).  ``dcp = Qjj w``.  The box force ``f_j = q dcp_j A_j n_j``
acts at the load point; nodal forces/moments are ``T^T f`` with the same rigid-arm matrix T
that gives the load-point displacements, so the virtual work is the same on both sides.
T (and the collocation-point and rotation matrices) are sparse: 24 entries per box row triple,
whatever the number of beam nodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np
import scipy.sparse

from .lattice import Lattice
from .options import RigidBodyDof, SplineInterpolation, check_option
from .planform import attach_to_polyline

__all__ = [
    "BeamSpline",
    "BoxMotion",
    "beam_spline",
    "box_motion",
    "rigid_body_motion",
    "control_surface_motion",
    "stack_motions",
    "downwash",
    "nodal_loads",
    "box_forces",
]

_EX = np.array([1.0, 0.0, 0.0])


def _skew(r: np.ndarray) -> np.ndarray:
    """(p, 3) -> (p, 3, 3) matrices [r]_x with [r]_x v = r x v."""
    z = np.zeros(r.shape[0])
    return np.stack([np.stack([z, -r[:, 2], r[:, 1]], -1),
                     np.stack([r[:, 2], z, -r[:, 0]], -1),
                     np.stack([-r[:, 1], r[:, 0], z], -1)], axis=1)


def _point_matrix(arm: np.ndarray, idx: np.ndarray, wts: np.ndarray,
                  n_dof: int) -> scipy.sparse.csr_array:
    """Sparse (3p, n_dof): u(p) = sum_c w_c (u_node_c - [p - a]_x theta_node_c), ``arm = p - a``.

    Row 3 i + k is component k of point i; per point and node 3 translation and 9 rotation
    entries (duplicates, e.g. the two equal nodes of NEAREST, are summed)."""
    p = arm.shape[0]
    minus_skew = -_skew(arm)                                # u = theta x r = -[r]_x theta
    rows = np.broadcast_to((3 * np.arange(p)[:, None, None, None]
                            + np.arange(3)[None, None, :, None]), (p, 2, 3, 4))
    base = 6 * idx[:, :, None, None]                        # (p, 2, 1, 1)
    k = np.arange(3)[None, None, :, None]
    cols = np.concatenate([np.broadcast_to(base + k, (p, 2, 3, 1)),
                           np.broadcast_to(base + 3 + np.arange(3)[None, None, None, :],
                                           (p, 2, 3, 3))], axis=3)
    w = wts[:, :, None, None]
    vals = np.concatenate([np.broadcast_to(w, (p, 2, 3, 1)),
                           w * minus_skew[:, None, :, :]], axis=3)
    return scipy.sparse.csr_array((vals.ravel(), (rows.ravel(), cols.ravel())),
                                  shape=(3 * p, n_dof))


def _rotation_matrix(idx: np.ndarray, wts: np.ndarray, n_dof: int) -> scipy.sparse.csr_array:
    """Sparse (3n, n_dof): section rotation vector theta_a = sum_c w_c theta_node_c."""
    n = idx.shape[0]
    rows = np.broadcast_to(3 * np.arange(n)[:, None, None] + np.arange(3)[None, None, :],
                           (n, 2, 3))
    cols = 6 * idx[:, :, None] + 3 + np.arange(3)[None, None, :]
    vals = np.broadcast_to(wts[:, :, None], (n, 2, 3))
    return scipy.sparse.csr_array((vals.ravel(), (rows.ravel(), cols.ravel())),
                                  shape=(3 * n, n_dof))


@dataclass(frozen=True)
class BeamSpline:
    """Rigid-arm spline of a lattice to beam nodes.

    node_positions : (m, 3) m      beam nodes of the reference line
    node_index     : (n, 2) int    the two nodes carrying each box (equal for NEAREST); global
                                   node numbers when the spline was built with ``node_ids``
    node_weight    : (n, 2) -      their weights (sum 1)
    attach         : (n, 3) m      attachment point on the reference line of each box
    load_arm       : (n, 3) m      load point minus attachment point
    colloc_arm     : (n, 3) m      collocation point minus attachment point
    n_dof          : int           length of the structural DOF vector the matrices act on

    The matrices (built on first use): sparse ``load_matrix``, ``colloc_matrix``,
    ``rotation_matrix`` (3n, n_dof), row 3 i + k = component k of box i: the load-point
    displacement, the collocation-point displacement and the box (section) rotation vector
    per structural DOF.  ``load``, ``colloc``, ``rotation`` are the same as dense (n, 3, n_dof)
    arrays (for inspection; the computations here use the sparse ones).
    """

    node_positions: np.ndarray
    node_index: np.ndarray
    node_weight: np.ndarray
    attach: np.ndarray
    load_arm: np.ndarray
    colloc_arm: np.ndarray
    n_dof: int

    @cached_property
    def load_matrix(self) -> scipy.sparse.csr_array:
        return _point_matrix(self.load_arm, self.node_index, self.node_weight, self.n_dof)

    @cached_property
    def colloc_matrix(self) -> scipy.sparse.csr_array:
        return _point_matrix(self.colloc_arm, self.node_index, self.node_weight, self.n_dof)

    @cached_property
    def rotation_matrix(self) -> scipy.sparse.csr_array:
        return _rotation_matrix(self.node_index, self.node_weight, self.n_dof)

    def _dense(self, mat) -> np.ndarray:
        return mat.toarray().reshape(self.node_index.shape[0], 3, self.n_dof)

    @property
    def load(self) -> np.ndarray:
        """(n, 3, n_dof) dense load-point displacement per structural DOF."""
        return self._dense(self.load_matrix)

    @property
    def colloc(self) -> np.ndarray:
        """(n, 3, n_dof) dense collocation-point displacement per structural DOF."""
        return self._dense(self.colloc_matrix)

    @property
    def rotation(self) -> np.ndarray:
        """(n, 3, n_dof) dense box rotation vector per structural DOF."""
        return self._dense(self.rotation_matrix)


def beam_spline(lattice: Lattice, node_positions: np.ndarray,
                interpolation: SplineInterpolation = SplineInterpolation.LINEAR,
                node_ids: np.ndarray | None = None, n_nodes: int | None = None) -> BeamSpline:
    """Spline of ``lattice`` to the beam nodes ``node_positions`` (m, 3) [m].

    node_positions : the reference line, nodes in order along it (e.g. port tip -> centre
                     body -> starboard tip for a whole flying wing)
    interpolation  : ``SplineInterpolation.LINEAR`` (between the two neighbouring nodes) or
                     ``SplineInterpolation.NEAREST``
    node_ids       : optional (m,) global node numbers of these nodes; the matrices then act on
                     the global DOF vector of ``n_nodes`` nodes (DOF 6 id + k), so that a
                     polyline through the nodes of several components can be splined at once
    """
    check_option(interpolation, SplineInterpolation, "interpolation")
    nodes = np.asarray(node_positions, dtype=float).reshape(-1, 3)
    m = nodes.shape[0]
    seg, t, a = attach_to_polyline(lattice.doublet, nodes)
    if m == 1:
        idx = np.zeros((lattice.n, 2), dtype=int)
        wts = np.array([[1.0, 0.0]]).repeat(lattice.n, axis=0)
    elif interpolation is SplineInterpolation.LINEAR:
        idx = np.stack([seg, seg + 1], axis=1)
        wts = np.stack([1.0 - t, t], axis=1)
    else:
        near = np.where(t < 0.5, seg, seg + 1)
        idx = np.stack([near, near], axis=1)
        wts = np.array([[1.0, 0.0]]).repeat(lattice.n, axis=0)
        a = nodes[near]
    n_dof = 6 * m
    if node_ids is not None:
        ids = np.asarray(node_ids, dtype=int).ravel()
        if ids.shape != (m,):
            raise ValueError(f"node_ids must have one entry per node ({m}), got {ids.shape}")
        n_all = int(n_nodes if n_nodes is not None else ids.max() + 1)
        idx = ids[idx]
        n_dof = 6 * n_all
    return BeamSpline(nodes, idx, wts, a, lattice.load_point - a, lattice.collocation - a,
                      int(n_dof))


@dataclass(frozen=True)
class BoxMotion:
    """Box motions of a set of modes (columns), what the downwash and the loads need.

    slope      : (n, nm) -    n . du/dx at the collocation points (du/dx = theta x e_x)
    normal_j   : (n, nm) m    n . u at the collocation points
    normal_k   : (n, nm) m    n . u at the load points (for generalised forces)
    """

    slope: np.ndarray
    normal_j: np.ndarray
    normal_k: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.slope.shape[1])


def box_motion(lattice: Lattice, spline: BeamSpline, modes: np.ndarray) -> BoxMotion:
    """Box motions of structural mode shapes ``modes`` (6m, nm) (or (6m,) for one mode)."""
    phi = np.asarray(modes, dtype=float)
    if phi.ndim == 1:
        phi = phi[:, None]
    nrm = lattice.normal
    n, nm = lattice.n, phi.shape[1]
    # n . (theta x e_x) = theta . (e_x x n)
    exn = np.cross(_EX, nrm)
    slope = np.einsum("ik,ikm->im", exn, (spline.rotation_matrix @ phi).reshape(n, 3, nm))
    nj = np.einsum("ik,ikm->im", nrm, (spline.colloc_matrix @ phi).reshape(n, 3, nm))
    nk = np.einsum("ik,ikm->im", nrm, (spline.load_matrix @ phi).reshape(n, 3, nm))
    return BoxMotion(slope, nj, nk)


def _rigid(lattice, translation, rotation, ref):
    """BoxMotion of rigid motions given as (nm, 3) translations and rotation vectors."""
    tr = np.atleast_2d(translation)
    th = np.atleast_2d(rotation)
    nrm = lattice.normal
    exn = np.cross(_EX, nrm)
    slope = exn @ th.T
    uj = tr[None, :, :] + np.cross(th[None, :, :], (lattice.collocation - ref)[:, None, :])
    uk = tr[None, :, :] + np.cross(th[None, :, :], (lattice.load_point - ref)[:, None, :])
    return BoxMotion(slope, np.einsum("ik,imk->im", nrm, uj), np.einsum("ik,imk->im", nrm, uk))


def rigid_body_motion(lattice: Lattice, reference_point=(0.0, 0.0, 0.0),
                      dofs: RigidBodyDof | Sequence[RigidBodyDof] = tuple(RigidBodyDof)
                      ) -> BoxMotion:
    """Rigid-body modes about ``reference_point`` [m], global frame, unit amplitudes.

    dofs: one :class:`~simulator.aero.options.RigidBodyDof` or a sequence of them, one mode
    (column) each, in the given order (default all six: X, Y, Z, ROLL, PITCH, YAW).  X, Y, Z
    are translations [m], ROLL, PITCH, YAW rotations [rad] about +x, +y, +z; PITCH > 0 is nose
    up, Z > 0 is up (heave).
    """
    if isinstance(dofs, RigidBodyDof):
        dofs = (dofs,)
    elif isinstance(dofs, (str, bytes)) or not isinstance(dofs, Sequence):
        check_option(dofs, RigidBodyDof, "dofs")      # raises: a string or another type
    if len(dofs) == 0:
        raise ValueError("dofs must name at least one RigidBodyDof")
    tr, th = [], []
    for i, d in enumerate(dofs):
        check_option(d, RigidBodyDof, f"dofs[{i}]")
        v = np.zeros(6)
        v[d.index] = 1.0
        tr.append(v[:3])
        th.append(v[3:])
    return _rigid(lattice, np.array(tr), np.array(th), np.asarray(reference_point, float))


def control_surface_motion(lattice: Lattice, control_surface: int | str) -> BoxMotion:
    """Unit (1 rad) deflection of a control surface, positive trailing edge down.

    The boxes tagged with the control surface rotate about their strip's hinge line: the
    leading edge (corner 1 -> corner 4) of the most forward control-surface box of the strip,
    oriented "left to right" (+y on a wing), so that +1 rad moves the trailing edge down.
    """
    cs = control_surface
    if isinstance(cs, str):
        cs = lattice.control_surface_names.index(cs)
    n = lattice.n
    slope = np.zeros((n, 1))
    nj = np.zeros((n, 1))
    nk = np.zeros((n, 1))
    sel = np.flatnonzero(lattice.control_surface == cs)
    if sel.size == 0:
        raise ValueError(f"no box belongs to control surface {control_surface!r}")
    exn = np.cross(_EX, lattice.normal)
    for strip in np.unique(lattice.strip[sel]):
        boxes = sel[lattice.strip[sel] == strip]
        first = boxes[np.argmin(lattice.chordwise[boxes])]
        h0 = lattice.corners[first, 0]
        axis = lattice.corners[first, 3] - h0
        axis = axis / np.linalg.norm(axis)
        nrm = lattice.normal[boxes]
        slope[boxes, 0] = exn[boxes] @ axis
        nj[boxes, 0] = np.einsum("ik,ik->i", nrm, np.cross(axis, lattice.collocation[boxes] - h0))
        nk[boxes, 0] = np.einsum("ik,ik->i", nrm, np.cross(axis, lattice.load_point[boxes] - h0))
    return BoxMotion(slope, nj, nk)


def stack_motions(*motions: BoxMotion) -> BoxMotion:
    """Concatenate the modes of several BoxMotions (columns in the given order)."""
    return BoxMotion(np.hstack([m.slope for m in motions]),
                     np.hstack([m.normal_j for m in motions]),
                     np.hstack([m.normal_k for m in motions]))


def downwash(motion: BoxMotion, k: float, c_ref: float) -> np.ndarray:
    """Downwash (n, nm) complex at ``k = omega c_ref / (2 U)``:
    ``w = -(n . du/dx + i (2k/c_ref) n . u)`` at the collocation points."""
    return -(motion.slope + 1j * (2.0 * k / c_ref) * motion.normal_j)


def box_forces(lattice: Lattice, delta_cp: np.ndarray, dynamic_pressure: float = 1.0):
    """Box forces (n, 3) [N] (or (n, 3, nm) for (n, nm) dcp): ``q dcp A n``."""
    dcp = np.asarray(delta_cp)
    fac = dynamic_pressure * lattice.area
    if dcp.ndim == 1:
        return (fac * dcp)[:, None] * lattice.normal
    return (fac[:, None] * dcp)[:, None, :] * lattice.normal[:, :, None]


def nodal_loads(spline: BeamSpline, forces: np.ndarray) -> np.ndarray:
    """Nodal forces and moments (6m,) [N, N m] of box forces (n, 3) acting at the load points.

    ``F = T^T f`` with T the load-point displacement matrix: equal virtual work,
    ``F . U = sum_j f_j . u_j(U)``.  (n, 3, nm) forces give (6m, nm).
    """
    f = np.asarray(forces)
    tt = spline.load_matrix.T
    if f.ndim == 2:
        return tt @ f.reshape(-1)
    return tt @ f.reshape(-1, f.shape[2])
