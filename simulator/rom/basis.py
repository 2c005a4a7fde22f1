"""The ROM basis of a clamped wing: truncated linear modes plus spanwise foreshortening modes.

Why the spanwise modes
----------------------
Large flap bending of a cantilever shortens its projected span: the tip moves inboard by about
1/2 int (w')^2 ds, a displacement *quadratic* in the bending amplitude and carried by the axial
(spanwise) DOFs, which no low-frequency linear mode contains.  Without it the recovered shape has
no foreshortening at all and the regression has to push the membrane relaxation into the cubic
terms of the bending equations.  Following the seed paper (section 2.1) spanwise modes are added
(two in the paper; the identification's default is three).  They are built from axial displacement fields -- either the quadratic fields implied by the
bending modes, u_ax(s) = -int_0^s phi_a' . phi_b' ds' (:func:`foreshortening_fields`), or the axial
parts of nonlinear static solutions (:func:`spanwise_fields_from_solutions`) -- reduced to the
dominant directions by a mass-weighted POD, Gram-Schmidt mass-orthogonalised against the linear
modes and each other, normalised to unit modal mass, and finally rotated so that their
stiffness block is diagonal.  Because the linear modes are eigenvectors, M-orthogonality implies
K-orthogonality (phi^T K psi = omega^2 phi^T M psi = 0), so the whole modal stiffness E1 is
diagonal and the modal mass is the identity, as in Eq. 3-4.  (For Ritz modes this holds only up to
the small coupling of the axial fields with the bending and torsion vectors; E1 is used as a full
matrix throughout.)

Projection
----------
q = (Phi^T M Phi)^-1 Phi^T M u with u the 6-DOF displacement (translations, rotation vectors):
the mass-weighted least-squares fit of u in the span of Phi (= Phi^T M u for this M-orthonormal
basis).

Which linear modes
------------------
On a wing whose section centre of mass lies off the elastic axis the clamped eigenmodes are
inertially coupled: the first flap mode carries some twist, and so does every mode after it.  A
static load then excites all of them, and the twist of a truncated modal sum converges slowly and
not monotonically (the reference flying wing's tip twist under lift with a tip force: -81 % after
the first mode, -1.6 % after ten), although the load itself, applied on the elastic axis, twists
nothing.  ``LinearModeSet.DECOUPLED_RITZ`` keeps the dynamics and fixes the statics: it takes the
lowest flap, chord and torsion modes of the wing with its section mass moved onto the reference
axis (pure bending and pure torsion shapes, whose span contains the static bending and torsion
responses to well below 1 %), and rotates them by a Rayleigh-Ritz solve with the true mass into
M-orthonormal, K-orthogonal Ritz modes, the best approximations of the coupled eigenmodes in that
span (the first five of the reference wing are exact to 0.01 %, the tenth to 0.6 %).
``LinearModeSet.COUPLED`` takes the eigenmodes themselves.

Mode classes
------------
Each linear mode is classed by where its strain energy sits, with the stiffness matrix rotated to
the nodal local frames (x spanwise along the beam, y chordwise, z flapwise): flap (u_z, r_y),
chord (u_y, r_z), torsion (r_x) or axial (u_x) -- the class with the largest share of
phi_g^T K_gg phi_g.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

import numpy as np
import scipy.linalg

from simulator.structure.assembly import mass_matrix
from simulator.structure.mesh import BeamMesh
from simulator.structure.modal import modal_analysis

MODE_CLASSES = ("flap", "chord", "torsion", "axial")
# local DOF index (0..5 = ux, uy, uz, rx, ry, rz in the node frame) of each class
_CLASS_DOFS = {"axial": (0,), "chord": (1, 5), "flap": (2, 4), "torsion": (3,)}


class LinearModeSet(Enum):
    """Which linear vectors span the bending/torsion part of the basis (see :func:`build_basis`)."""

    COUPLED = "coupled"  # eigenmodes of the clamped wing, lowest first within each class
    DECOUPLED_RITZ = "decoupled_ritz"  # Ritz modes in the span of the section-decoupled modes


@dataclass(frozen=True)
class RomBasis:
    """M-orthonormal ROM basis.

    shapes         : (n_dof, n)  basis vectors in full DOFs (0 on fixed DOFs)
    labels         : (n,) names, e.g. "flap1", "chord1", "torsion1", "span1"
    kinds          : (n,) class of each vector: flap, chord, torsion, axial or spanwise
    frequencies_hz : (n,) natural frequency of each vector, sqrt(E1_ii / M_ii) / 2 pi [Hz]
    mass           : (n, n) Phi^T M Phi (identity up to round-off)
    stiffness      : (n, n) Phi^T K Phi = E1 (diagonal up to round-off)
    projector      : (n, n_dof) (Phi^T M Phi)^-1 Phi^T M
    fixed_dofs     : (k,) int
    """

    shapes: np.ndarray
    labels: tuple[str, ...]
    kinds: tuple[str, ...]
    frequencies_hz: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    projector: np.ndarray
    fixed_dofs: np.ndarray

    @property
    def n(self) -> int:
        return int(self.shapes.shape[1])

    def project(self, displacement: np.ndarray) -> np.ndarray:
        """q for u (n_nodes, 6), (n_dof,) or a batch (k, n_dof) -> (n,) or (k, n)."""
        u = np.asarray(displacement, float)
        if u.ndim == 2 and u.shape[1] == 6 and u.shape[0] * 6 == self.shapes.shape[0]:
            u = u.reshape(-1)
        return u @ self.projector.T

    def recover(self, q: np.ndarray) -> np.ndarray:
        """u = Phi q as (n_nodes, 6)."""
        return (self.shapes @ np.asarray(q, float)).reshape(-1, 6)

    def select(self, keep: np.ndarray | list[int]) -> "RomBasis":
        """Sub-basis of the given columns (still M-orthonormal)."""
        keep = np.asarray(keep, int)
        mass = self.mass[np.ix_(keep, keep)]
        # Phi^T M = (Phi^T M Phi) P for the full projector P
        proj = np.linalg.solve(mass, (self.mass @ self.projector)[keep])
        return replace(
            self,
            shapes=self.shapes[:, keep],
            labels=tuple(self.labels[i] for i in keep),
            kinds=tuple(self.kinds[i] for i in keep),
            frequencies_hz=self.frequencies_hz[keep],
            mass=mass,
            stiffness=self.stiffness[np.ix_(keep, keep)],
            projector=proj,
        )

    def without_kind(self, kind: str) -> "RomBasis":
        """Drop every vector of one kind (e.g. "spanwise")."""
        return self.select([i for i, k in enumerate(self.kinds) if k != kind])


# ---- geometry helpers ---------------------------------------------------------------------------
def element_frames(mesh: BeamMesh) -> np.ndarray:
    """(e, 3, 3) rows = local x (a -> b), y = z cross x, z (zref made normal to x)."""
    a, b = mesh.elements[:, 0], mesh.elements[:, 1]
    x = mesh.nodes[b] - mesh.nodes[a]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    z = mesh.zref - np.sum(mesh.zref * x, axis=1, keepdims=True) * x
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


def node_frames(mesh: BeamMesh) -> np.ndarray:
    """(n_nodes, 3, 3) nodal frames: the mean of the adjacent element frames, re-orthonormalised."""
    ef = element_frames(mesh)
    acc = np.zeros((mesh.n_nodes, 3, 3))
    for k in (0, 1):
        np.add.at(acc, mesh.elements[:, k], ef)
    x = acc[:, 0]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    z = acc[:, 2] - np.sum(acc[:, 2] * x, axis=1, keepdims=True) * x
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _to_node_frames(mesh: BeamMesh, vectors: np.ndarray) -> np.ndarray:
    """Full-DOF vectors (n_dof, m) -> nodal-frame components (n_nodes, 6, m)."""
    nf = node_frames(mesh)
    v = vectors.reshape(mesh.n_nodes, 2, 3, -1)
    return np.einsum("nij,nkjm->nkim", nf, v).reshape(mesh.n_nodes, 6, -1)


def _dense(A) -> np.ndarray:
    return A.toarray() if hasattr(A, "toarray") else np.asarray(A, float)


# ---- linear modes -------------------------------------------------------------------------------
def linear_modes(K, M, fixed_dofs: np.ndarray, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest n_modes of K phi = omega^2 M phi with the fixed DOFs held at zero.

    Returns (frequencies [Hz] (m,), shapes (n_dof, m)) mass-normalised, zero on fixed DOFs, each
    with its largest component positive (uses :func:`simulator.structure.modal.modal_analysis`).
    """
    n_free = K.shape[0] - np.unique(np.asarray(fixed_dofs, int)).size
    res = modal_analysis(K, M, np.asarray(fixed_dofs, int), min(int(n_modes), n_free))
    return res.frequencies, _sign_convention(res.shapes)


def decoupled_section_mesh(mesh: BeamMesh) -> BeamMesh:
    """The mesh with every section and point-mass centre of mass moved onto the reference axis
    (torsional inertias kept): its bending and torsion modes are uncoupled."""
    lumped = replace(mesh.lumped, offset=np.zeros_like(mesh.lumped.offset))
    return replace(mesh, cg_offset=np.zeros_like(mesh.cg_offset), lumped=lumped)


def ritz_modes(K: np.ndarray, M: np.ndarray, vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayleigh-Ritz modes of (K, M) in the span of ``vectors`` (n_dof, m).

    Returns (frequencies [Hz] (m,), shapes (n_dof, m)): M-orthonormal, K-orthogonal, sign as
    :func:`linear_modes`.
    """
    Kr, Mr = vectors.T @ K @ vectors, vectors.T @ M @ vectors
    w2, R = scipy.linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), _sign_convention(vectors @ R)


def _sign_convention(shapes: np.ndarray) -> np.ndarray:
    out = shapes.copy()
    for j in range(out.shape[1]):
        v = out[:, j]
        idx = int(np.argmax(np.abs(v)))
        if v[idx] < 0:
            out[:, j] = -v
    return out


def classify_modes(mesh: BeamMesh, K, shapes: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
    """Class of each mode by dominant strain energy in the nodal frames.

    Returns (kinds (m,), energy fractions (m, 4) in MODE_CLASSES order).
    """
    K = _dense(K)
    nf = node_frames(mesh)
    n = mesh.n_nodes
    T = np.zeros((6 * n, 6 * n))
    for i in range(n):
        T[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] = nf[i]
        T[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] = nf[i]
    Kl = T @ K @ T.T
    vl = T @ shapes
    local_dof = np.tile(np.arange(6), n)
    fr = np.zeros((shapes.shape[1], len(MODE_CLASSES)))
    for c, name in enumerate(MODE_CLASSES):
        idx = np.flatnonzero(np.isin(local_dof, _CLASS_DOFS[name]))
        vg = vl[idx]
        fr[:, c] = np.einsum("im,ij,jm->m", vg, Kl[np.ix_(idx, idx)], vg)
    fr = np.clip(fr, 0, None)
    fr /= np.maximum(fr.sum(axis=1, keepdims=True), 1e-300)
    kinds = tuple(MODE_CLASSES[int(k)] for k in np.argmax(fr, axis=1))
    return kinds, fr


# ---- spanwise (foreshortening) fields -----------------------------------------------------------
def _root_order(mesh: BeamMesh, fixed_dofs: np.ndarray) -> list[tuple[int, int, int]]:
    """Elements in breadth-first order from the clamped node(s): (element, from node, to node)."""
    fixed_nodes = set((np.asarray(fixed_dofs, int) // 6).tolist()) or {0}
    adj: dict[int, list[tuple[int, int]]] = {}
    for e, (a, b) in enumerate(mesh.elements):
        adj.setdefault(int(a), []).append((e, int(b)))
        adj.setdefault(int(b), []).append((e, int(a)))
    seen = set(fixed_nodes)
    order, frontier = [], sorted(fixed_nodes)
    while frontier:
        nxt = []
        for a in frontier:
            for e, b in adj.get(a, []):
                if b not in seen:
                    seen.add(b)
                    order.append((e, a, b))
                    nxt.append(b)
        frontier = nxt
    return order


def foreshortening_fields(
    mesh: BeamMesh, fixed_dofs: np.ndarray, shapes: np.ndarray, pairs: list[tuple[int, int]]
) -> np.ndarray:
    """Axial displacement fields of second order in the bending modes.

    For a pair (a, b) of mode columns, u(s) = -int_0^s (v_a' v_b' + w_a' w_b') ds' along the beam
    from the clamp (v, w: chordwise and flapwise deflection in the element frame, slopes from the
    Hermite cubic of the nodal translations and rotations, 3-point Gauss per element), directed
    along the nodal spanwise axis.  Returns (n_dof, len(pairs)); rotations are zero.
    """
    ef = element_frames(mesh)
    nf = node_frames(mesh)
    u = shapes.reshape(mesh.n_nodes, 6, -1)
    gauss = np.array([0.5 - np.sqrt(15) / 10, 0.5, 0.5 + np.sqrt(15) / 10])
    wts = np.array([5, 8, 5]) / 18.0
    s_val = np.zeros((mesh.n_nodes, len(pairs)))
    for e, a, b in _root_order(mesh, fixed_dofs):
        x, y, z = ef[e]
        sgn = 1.0 if (a, b) == tuple(mesh.elements[e]) else -1.0
        L = float(np.linalg.norm(mesh.nodes[b] - mesh.nodes[a]))
        # deflections along y and z, slopes d/ds along the direction a -> b (s = sgn * x)
        xs = sgn * x
        va, vb = u[a, :3].T @ y, u[b, :3].T @ y  # (m,)
        wa, wb = u[a, :3].T @ z, u[b, :3].T @ z
        # small rotation theta: d(position)/ds = theta x xs -> slope along y: (theta x xs).y
        ta, tb = u[a, 3:].T, u[b, 3:].T  # (m, 3)
        sva, svb = np.cross(ta, xs) @ y, np.cross(tb, xs) @ y
        swa, swb = np.cross(ta, xs) @ z, np.cross(tb, xs) @ z
        integ = np.zeros(len(pairs))
        for g, wg in zip(gauss, wts):
            h1 = 6 * g * (1 - g) / L
            h2 = 1 - 4 * g + 3 * g * g
            h3 = -2 * g + 3 * g * g
            vp = (vb - va) * h1 + sva * h2 + svb * h3
            wp = (wb - wa) * h1 + swa * h2 + swb * h3
            for k, (i, j) in enumerate(pairs):
                integ[k] += wg * L * (vp[i] * vp[j] + wp[i] * wp[j])
        s_val[b] = s_val[a] - integ
    out = np.zeros((mesh.n_nodes, 6, len(pairs)))
    out[:, :3, :] = nf[:, 0, :, None] * s_val[:, None, :]
    return out.reshape(mesh.n_dof, len(pairs))


def spanwise_fields_from_solutions(mesh: BeamMesh, displacements: np.ndarray) -> np.ndarray:
    """Axial (spanwise) parts of displacement fields: (k, n_dof) -> (n_dof, k).

    At each node the translation is projected on the nodal spanwise axis; rotations are dropped.
    """
    nf = node_frames(mesh)
    u = np.asarray(displacements, float).reshape(-1, mesh.n_nodes, 6)
    ax = np.einsum("kni,ni->kn", u[:, :, :3], nf[:, 0])
    out = np.zeros((u.shape[0], mesh.n_nodes, 6))
    out[:, :, :3] = ax[:, :, None] * nf[None, :, 0]
    return out.reshape(u.shape[0], -1).T


def dominant_fields(fields: np.ndarray, M, n: int, orthogonal_to: np.ndarray | None = None) -> np.ndarray:
    """The n dominant M-orthonormal directions of a set of fields (n_dof, k) (mass-weighted POD).

    Components along ``orthogonal_to`` (n_dof, m), assumed M-orthonormal, are removed first.
    """
    M = _dense(M)
    F = np.asarray(fields, float)
    if orthogonal_to is not None:
        F = F - orthogonal_to @ (orthogonal_to.T @ (M @ F))
    G = F.T @ M @ F
    w, V = np.linalg.eigh(G)
    order = np.argsort(w)[::-1][:n]
    if np.any(w[order] <= 1e-14 * max(w.max(), 1e-300)):
        raise ValueError("fewer independent spanwise fields than requested")
    Psi = F @ (V[:, order] / np.sqrt(w[order]))
    return _sign_convention(_mgs(Psi, M, orthogonal_to))


def _mgs(vectors: np.ndarray, M: np.ndarray, against: np.ndarray | None) -> np.ndarray:
    """Modified Gram-Schmidt in the M inner product (twice, for round-off)."""
    out = vectors.copy()
    for _ in range(2):
        for j in range(out.shape[1]):
            v = out[:, j]
            if against is not None:
                v = v - against @ (against.T @ (M @ v))
            for i in range(j):
                v = v - out[:, i] * (out[:, i] @ M @ v)
            out[:, j] = v / np.sqrt(v @ M @ v)
    return out


# ---- static correction vectors ------------------------------------------------------------------
def static_correction_vectors(K, M, fixed_dofs: np.ndarray, loads: np.ndarray, n: int,
                              modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static corrections of the truncated modal basis ``modes`` (n_dof, m), M-orthonormal
    eigenvectors of (K, M).

    The linear static responses x_j = K^-1 f_j to the loads (n_dof, k) (fixed DOFs held at zero)
    are taken in order; each is Gram-Schmidt M-orthogonalised against the modes and the previous
    corrections and kept if at least 1e-6 of it (in the M norm) lies outside them, until n are
    kept.  The kept vectors are normalised to unit modal mass and rotated so that their stiffness
    block is diagonal (Rayleigh-Ritz within their span).  M-orthogonality to the eigenvectors
    implies K-orthogonality, so the whole E1 stays diagonal.  Returns (vectors (n_dof, n'),
    their E1 diagonal (n',)) with n' <= n.
    """
    Kd, Md = _dense(K), _dense(M)
    F = np.asarray(loads, float).reshape(Kd.shape[0], -1)
    free = np.setdiff1d(np.arange(Kd.shape[0]), np.asarray(fixed_dofs, int))
    X = np.zeros_like(F)
    X[free] = np.linalg.solve(Kd[np.ix_(free, free)], F[free])
    kept: list[np.ndarray] = []
    for j in range(X.shape[1]):
        if len(kept) >= n:
            break
        x = X[:, j]
        x0 = np.sqrt(max(x @ Md @ x, 0.0))
        if x0 == 0.0:
            continue
        v = x.copy()
        for _ in range(2):
            v = v - modes @ (modes.T @ (Md @ v))
            for u in kept:
                v = v - u * (u @ Md @ v)
        nv = np.sqrt(max(v @ Md @ v, 0.0))
        if nv <= 1e-6 * x0:
            continue
        kept.append(v / nv)
    if not kept:
        return np.zeros((Kd.shape[0], 0)), np.zeros(0)
    Xs = np.column_stack(kept)
    Kss = Xs.T @ Kd @ Xs
    w2, R = np.linalg.eigh(0.5 * (Kss + Kss.T))
    Xs = _mgs(_sign_convention(Xs @ R), Md, modes)
    return Xs, w2


# ---- the basis ----------------------------------------------------------------------------------
def build_basis(
    mesh: BeamMesh,
    K,
    M,
    fixed_dofs: np.ndarray,
    *,
    n_flap: int = 5,
    n_chord: int = 2,
    n_torsion: int = 2,
    n_axial: int = 0,
    n_spanwise: int = 2,
    spanwise_fields: np.ndarray | None = None,
    n_candidates: int = 40,
    modes: tuple[np.ndarray, np.ndarray] | None = None,
    n_static: int = 0,
    static_loads: np.ndarray | None = None,
    mode_set: LinearModeSet = LinearModeSet.COUPLED,
) -> RomBasis:
    """Truncated linear modes of each class plus ``n_spanwise`` foreshortening modes.

    K, M            : (n_dof, n_dof) linear FE stiffness and mass (dense or sparse), full DOFs
    spanwise_fields : (n_dof, k) axial fields to build the spanwise modes from (e.g.
                      :func:`spanwise_fields_from_solutions` of nonlinear static solutions);
                      default: the quadratic foreshortening fields of all pairs of the selected
                      flap and chord modes, weighted by their static flexibilities 1/omega^2
    modes           : optional precomputed (frequencies_hz, shapes) of the clamped structure
                      (with ``DECOUPLED_RITZ``: of the section-decoupled structure)
    mode_set        : the eigenmodes themselves, or Ritz modes in the span of the modes of the
                      section-decoupled wing (see the module notes); classes and labels follow
                      the vectors actually kept
    n_static        : static correction vectors added after the linear modes (before the spanwise
                      ones), from ``static_loads`` (n_dof, k) by :func:`static_correction_vectors`;
                      labelled "static1", ..., classed flap / chord / torsion / axial like the modes
    Linear modes are taken lowest-first within each class from the ``n_candidates`` lowest modes,
    doubled (up to all) while a class has too few there (a fine mesh has many flap and torsion
    modes below its higher chord modes: the Goland wing of 40 elements, one chord mode in 40).
    """
    Kd, Md = _dense(K), _dense(M)
    want = {"flap": n_flap, "chord": n_chord, "torsion": n_torsion, "axial": n_axial}
    n_free = Kd.shape[0] - np.unique(np.asarray(fixed_dofs, int)).size
    n = min(int(n_candidates), n_free)
    Msel = Md if mode_set is LinearModeSet.COUPLED else _dense(mass_matrix(decoupled_section_mesh(mesh)))
    while True:
        if modes is None:
            freq, shapes = linear_modes(Kd, Msel, fixed_dofs, n)
        else:
            freq, shapes = np.asarray(modes[0], float), np.asarray(modes[1], float)
        kinds, _ = classify_modes(mesh, Kd, shapes)
        picked = [j for j, k in enumerate(kinds) if kinds[:j].count(k) < want[k]]  # the lowest of each class
        short = {k: want[k] - kinds.count(k) for k in want if kinds.count(k) < want[k]}
        if not short or modes is not None or n >= n_free:
            break
        n = min(2 * n, n_free)
    if short:
        raise ValueError(f"not enough linear modes of each class in {len(kinds)} candidates: {short}")
    Phi = shapes[:, picked]
    freq = np.asarray(freq)[picked]
    if mode_set is LinearModeSet.DECOUPLED_RITZ:
        freq, Phi = ritz_modes(Kd, Md, Phi)
    kept, _ = classify_modes(mesh, Kd, Phi)
    lab_count = {k: 0 for k in MODE_CLASSES}
    labels, kind_list = [], []
    for k in kept:
        lab_count[k] += 1
        labels.append(f"{k}{lab_count[k]}")
        kind_list.append(k)
    freqs = list(freq)

    if n_static > 0:
        if static_loads is None:
            raise ValueError("n_static > 0 needs static_loads")
        Xs, w2s = static_correction_vectors(Kd, Md, fixed_dofs, static_loads, n_static, Phi)
        skinds, _ = classify_modes(mesh, Kd, Xs)
        Phi = np.hstack([Phi, Xs])
        for k in range(Xs.shape[1]):
            labels.append(f"static{k + 1}")
            kind_list.append(skinds[k])
        freqs += list(np.sqrt(np.clip(w2s, 0, None)) / (2 * np.pi))

    if n_spanwise > 0:
        if spanwise_fields is None:
            bend = [i for i, k in enumerate(kept) if k in ("flap", "chord")]
            pairs = [(a, b) for ia, a in enumerate(bend) for b in bend[ia:]]
            fields = foreshortening_fields(mesh, fixed_dofs, Phi, pairs)
            w = 1.0 / (2 * np.pi * np.asarray(freq)) ** 2
            fields = fields * np.array([w[a] * w[b] for a, b in pairs])[None, :]
        else:
            fields = np.asarray(spanwise_fields, float)
        # M-orthonormal already: the Ritz solve only diagonalises their stiffness block
        f_span, Psi = ritz_modes(Kd, Md, dominant_fields(fields, Md, n_spanwise, orthogonal_to=Phi))
        Phi = np.hstack([Phi, Psi])
        for k in range(n_spanwise):
            labels.append(f"span{k + 1}")
            kind_list.append("spanwise")
        freqs += list(f_span)
    mass = Phi.T @ Md @ Phi
    stiff = Phi.T @ Kd @ Phi
    projector = np.linalg.solve(mass, Phi.T @ Md)
    return RomBasis(
        shapes=Phi,
        labels=tuple(labels),
        kinds=tuple(kind_list),
        frequencies_hz=np.asarray(freqs),
        mass=mass,
        stiffness=stiff,
        projector=projector,
        fixed_dofs=np.asarray(fixed_dofs, int),
    )
