"""Lifting-surface planforms and their box grids: undeformed and deformed lattices.

A :class:`Planform` describes one lifting surface by spanwise defining stations (leading-edge
point, chord, twist about a chordwise twist axis, box counts and spacings, control surfaces),
linear in between; :func:`rectangular_wing` is the planform of a rectangular wing.
:func:`planform_grid` places the corner points of its boxes (:class:`SurfaceGrid`, strip by
strip, the hinge lines on chordwise box edges), and :func:`lattice_from_grid` and
:func:`build_lattice` turn such grids into a :class:`~simulator.aero.lattice.Lattice`.
:func:`deform_lattice` rebuilds the lattice on a deformed beam reference line: each chordwise
section, attached to the line by :func:`attach_to_polyline`, moves rigidly with it.

Frame, units and box corner order are those of :mod:`simulator.aero.lattice` (Nastran
aerodynamic frame: x aft, y starboard, z up; lengths in metres, angles in radians).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from simulator.model.aircraft import ControlSurface  # one definition for model and lattice

from .lattice import Lattice, _unit
from .options import Spacing, check_option

__all__ = [
    "ControlSurface",
    "Planform",
    "SurfaceGrid",
    "planform_grid",
    "lattice_from_grid",
    "build_lattice",
    "rectangular_wing",
    "attach_to_polyline",
    "deform_lattice",
]


# --------------------------------------------------------------------------------------------
# Planform description
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Planform:
    """One lifting surface described by spanwise defining stations (linear in between).

    leading_edge : (s, 3) m    leading-edge points of the stations, model frame.  Any station
                               order: :func:`build_lattice` orders the boxes so that their
                               normals point up (+z component).
    chord        : (s,) m      chord, along +x before twist
    twist        : (s,) rad    incidence, nose-up positive, rotation about the twist axis
                               (default 0)
    twist_axis   : float or (s,) -  chord fraction of the twist axis from the leading edge
                               (0 = twist about the leading edge; pass the elastic-axis
                               fraction for a model that twists about the elastic axis)
    span_coordinate : (s,) or None  monotonic station coordinate used to place control surfaces
                               (default: the leading-edge y)
    n_span       : int or (s-1,) ints  spanwise boxes per segment between stations
    n_chord      : int         chordwise boxes (the same for every strip)
    span_spacing : Spacing     box edges in each segment (``Spacing.COSINE`` clusters towards
                               both ends of the segment; default ``Spacing.UNIFORM``)
    chord_spacing: Spacing     chordwise box edges (``Spacing.COSINE`` clusters towards leading
                               and trailing edge, and towards the hinge lines)
    chord_fractions : (n_chord+1,) or None  explicit chordwise box edges (0 ... 1), overriding
                               n_chord and chord_spacing; must contain every hinge fraction
    control_surfaces : tuple[ControlSurface, ...]
    surface_id   : int         tag copied into ``Lattice.surface_id``
    name         : str

    Sections are rigid straight chord lines: twist rotates the chord about the twist axis point
    (leading edge + twist_axis * chord * x_hat), around the local spanwise direction (the segment
    direction projected on the y-z plane), positive nose up.
    """

    leading_edge: np.ndarray
    chord: np.ndarray
    twist: np.ndarray | None = None
    twist_axis: float | np.ndarray = 0.0
    span_coordinate: np.ndarray | None = None
    n_span: int | Sequence[int] = 8
    n_chord: int = 4
    span_spacing: Spacing = Spacing.UNIFORM
    chord_spacing: Spacing = Spacing.UNIFORM
    chord_fractions: np.ndarray | None = None
    control_surfaces: tuple[ControlSurface, ...] = ()
    surface_id: int = 0
    name: str = ""

    def __post_init__(self) -> None:
        setter = object.__setattr__
        le = np.array(self.leading_edge, dtype=float)
        if le.ndim != 2 or le.shape[1] != 3 or le.shape[0] < 2:
            raise ValueError("leading_edge must be (s, 3) with s >= 2")
        s = le.shape[0]
        chord = np.broadcast_to(np.asarray(self.chord, dtype=float), (s,)).copy()
        if np.any(chord <= 0.0):
            raise ValueError("chords must be positive")
        twist = np.zeros(s) if self.twist is None else np.broadcast_to(
            np.asarray(self.twist, dtype=float), (s,)).copy()
        axis = np.broadcast_to(np.asarray(self.twist_axis, dtype=float), (s,)).copy()
        span = le[:, 1].copy() if self.span_coordinate is None else np.asarray(
            self.span_coordinate, dtype=float).reshape(s).copy()
        n_span = np.broadcast_to(np.asarray(self.n_span, dtype=int), (s - 1,)).copy()
        if np.any(n_span < 1) or int(self.n_chord) < 1:
            raise ValueError("box counts must be >= 1")
        check_option(self.span_spacing, Spacing, "span_spacing")
        check_option(self.chord_spacing, Spacing, "chord_spacing")
        setter(self, "leading_edge", le)
        setter(self, "chord", chord)
        setter(self, "twist", twist)
        setter(self, "twist_axis", axis)
        setter(self, "span_coordinate", span)
        setter(self, "n_span", tuple(int(v) for v in n_span))
        setter(self, "control_surfaces", tuple(self.control_surfaces))
        if self.chord_fractions is not None:
            cf = np.asarray(self.chord_fractions, dtype=float)
            if cf[0] != 0.0 or cf[-1] != 1.0 or np.any(np.diff(cf) <= 0):
                raise ValueError("chord_fractions must increase from 0 to 1")
            setter(self, "chord_fractions", cf)
            setter(self, "n_chord", len(cf) - 1)

    def chordwise_fractions(self) -> np.ndarray:
        """(n_chord+1,) chordwise box edges as chord fractions; hinge lines are box edges."""
        hinges = sorted({float(cs.hinge_chord_fraction) for cs in self.control_surfaces})
        if self.chord_fractions is not None:
            for h in hinges:
                if np.min(np.abs(self.chord_fractions - h)) > 1e-9:
                    raise ValueError(f"hinge fraction {h} is not a chordwise box edge")
            return self.chord_fractions
        breaks = [0.0] + [h for h in hinges if 0.0 < h < 1.0] + [1.0]
        nseg = len(breaks) - 1
        nc = int(self.n_chord)
        if nc < nseg:
            raise ValueError("n_chord too small for the control-surface hinge lines")
        lengths = np.diff(breaks)
        # boxes per chordwise segment proportional to its length, at least one each
        counts = np.maximum(1, np.floor(lengths / lengths.sum() * nc).astype(int))
        while counts.sum() < nc:
            counts[np.argmax(lengths / counts)] += 1
        while counts.sum() > nc:
            j = np.argmax(np.where(counts > 1, counts / lengths, -1.0))
            counts[j] -= 1
        out = [0.0]
        for a, b, m in zip(breaks[:-1], breaks[1:], counts):
            t = _spacing(int(m), self.chord_spacing)
            out.extend(list(a + (b - a) * t[1:]))
        return np.array(out)


def _spacing(n: int, kind: Spacing) -> np.ndarray:
    """(n+1,) box edges on [0, 1]."""
    t = np.linspace(0.0, 1.0, n + 1)
    if kind is Spacing.COSINE:
        t = 0.5 * (1.0 - np.cos(np.pi * t))
    return t


@dataclass(frozen=True)
class SurfaceGrid:
    """Section grid of one planform: the corner points of its boxes, strip by strip.

    points          : (ne, nc+1, 3) m  point j of edge section i (ne = strips + 1 spanwise box
                                       edges, ordered "left to right"; j from LE to TE)
    span_coordinate : (ne,)            planform span coordinate of each edge section
    control_surface : (ne-1, nc) int   local control-surface index of each box (-1 none)
    axis_points     : (ne, 3) m        twist-axis point of each (undeformed) edge section
    """

    points: np.ndarray
    span_coordinate: np.ndarray
    control_surface: np.ndarray
    axis_points: np.ndarray


def planform_grid(planform: Planform) -> SurfaceGrid:
    """Corner-point grid of a planform (undeformed)."""
    p = planform
    le, chord, twist, axis, span = (
        p.leading_edge, p.chord, p.twist, p.twist_axis, p.span_coordinate)
    s = le.shape[0]
    # spanwise segment directions projected on the y-z plane
    seg = le[1:] - le[:-1]
    seg[:, 0] = 0.0
    seg_dir = _unit(seg)
    station_dir = np.zeros((s, 3))
    station_dir[:-1] += seg_dir
    station_dir[1:] += seg_dir
    station_dir = _unit(station_dir)
    # edge sections: (segment, parameter t)
    seg_idx, ts = [], []
    for i, nbox in enumerate(p.n_span):
        t = _spacing(nbox, p.span_spacing)
        if i > 0:
            t = t[1:]
        seg_idx.extend([i] * len(t))
        ts.extend(list(t))
    seg_idx = np.array(seg_idx)
    ts = np.array(ts)
    a, b = seg_idx, seg_idx + 1
    w0, w1 = (1.0 - ts), ts

    def lerp(v):
        v = np.asarray(v)
        if v.ndim == 1:
            return w0 * v[a] + w1 * v[b]
        return w0[:, None] * v[a] + w1[:, None] * v[b]

    e_le, e_chord, e_twist, e_axis, e_span = (lerp(le), lerp(chord), lerp(twist), lerp(axis),
                                              lerp(span))
    # spanwise direction: the segment direction inside a segment, the mean at stations
    sdir = seg_dir[seg_idx].copy()
    at_a, at_b = ts == 0.0, ts == 1.0
    sdir[at_a] = station_dir[a[at_a]]
    sdir[at_b] = station_dir[b[at_b]]
    ex = np.array([1.0, 0.0, 0.0])
    n0 = _unit(np.cross(ex, sdir))
    # orientation: boxes "left to right" so that the normals point up (+z)
    flip = bool(np.sum(n0[:, 2]) < 0.0)
    if flip:
        n0 = -n0
    cdir = np.cos(e_twist)[:, None] * ex - np.sin(e_twist)[:, None] * n0
    axis_pt = e_le + (e_axis * e_chord)[:, None] * ex
    xi = p.chordwise_fractions()
    pts = (axis_pt[:, None, :]
           + ((xi[None, :] - e_axis[:, None]) * e_chord[:, None])[:, :, None] * cdir[:, None, :])
    if flip:
        pts = pts[::-1].copy()
        e_span = e_span[::-1].copy()
        axis_pt = axis_pt[::-1].copy()
    ne, nc = pts.shape[0], len(xi) - 1
    cs = -np.ones((ne - 1, nc), dtype=int)
    mid_span = 0.5 * (e_span[1:] + e_span[:-1])
    for icsf, c in enumerate(p.control_surfaces):
        lo, hi = min(c.span_start, c.span_end), max(c.span_start, c.span_end)
        in_span = (mid_span >= lo - 1e-12) & (mid_span <= hi + 1e-12)
        aft = xi[:-1] >= c.hinge_chord_fraction - 1e-9
        cs[np.ix_(in_span, aft)] = icsf
    return SurfaceGrid(pts, e_span, cs, axis_pt)


def lattice_from_grid(grids: Sequence[SurfaceGrid], planforms: Sequence[Planform]) -> Lattice:
    """Lattice of a set of section grids (one per planform, possibly deformed)."""
    corners, sid, csf, strip, chordw, names = [], [], [], [], [], []
    strip0 = 0
    for g, p in zip(grids, planforms):
        pts = g.points
        ne, ncp = pts.shape[:2]
        nc = ncp - 1
        c = np.empty((ne - 1, nc, 4, 3))
        c[:, :, 0] = pts[:-1, :-1]
        c[:, :, 1] = pts[:-1, 1:]
        c[:, :, 2] = pts[1:, 1:]
        c[:, :, 3] = pts[1:, :-1]
        corners.append(c.reshape(-1, 4, 3))
        sid.append(np.full((ne - 1) * nc, p.surface_id))
        local = g.control_surface.reshape(-1)
        glob = np.where(local >= 0, local + len(names), -1)
        names.extend([cs.name or f"{p.name}_cs{i}" for i, cs in enumerate(p.control_surfaces)])
        csf.append(glob)
        strip.append(np.repeat(np.arange(ne - 1) + strip0, nc))
        chordw.append(np.tile(np.arange(nc), ne - 1))
        strip0 += ne - 1
    return Lattice(np.concatenate(corners), np.concatenate(sid), np.concatenate(csf),
                   np.concatenate(strip), np.concatenate(chordw), tuple(names))


def _as_list(planforms) -> list[Planform]:
    return [planforms] if isinstance(planforms, Planform) else list(planforms)


def build_lattice(planforms: Planform | Sequence[Planform]) -> Lattice:
    """Undeformed lattice of one planform or of several (concatenated in the given order)."""
    pl = _as_list(planforms)
    return lattice_from_grid([planform_grid(p) for p in pl], pl)


def rectangular_wing(
    span: float,
    chord: float,
    n_span: int,
    n_chord: int,
    *,
    dihedral: float = 0.0,
    full_span: bool = True,
    span_spacing: Spacing = Spacing.UNIFORM,
    chord_spacing: Spacing = Spacing.UNIFORM,
) -> Planform:
    """Planform of a rectangular wing, leading edge on the y axis.

    span     : m  full span (tip to tip) when ``full_span``, else the semispan (root at y = 0)
    n_span   : boxes over the modelled span (full or half)
    dihedral : rad  both halves rise outboard (V shape)
    """
    if full_span:
        h = 0.5 * span
        le = np.array([[0.0, -h, h * np.tan(dihedral)], [0.0, 0.0, 0.0],
                       [0.0, h, h * np.tan(dihedral)]])
        if n_span % 2:
            raise ValueError("full-span wing needs an even n_span (a box edge at y = 0)")
        ns = (n_span // 2, n_span // 2)
    else:
        le = np.array([[0.0, 0.0, 0.0], [0.0, span, span * np.tan(dihedral)]])
        ns = (n_span,)
    return Planform(leading_edge=le, chord=np.full(le.shape[0], chord), n_span=ns,
                    n_chord=n_chord, span_spacing=span_spacing, chord_spacing=chord_spacing)


# --------------------------------------------------------------------------------------------
# Lattices on a deformed reference line
# --------------------------------------------------------------------------------------------
def attach_to_polyline(points: np.ndarray, polyline: np.ndarray):
    """Attach points to the nearest point of a polyline, nearest in the y-z plane.

    A streamwise section of a wing (constant y, z) is thus attached to the beam cross-section at
    its span station, for unswept and swept beams and for dihedral.

    points   : (p, 3) m
    polyline : (m, 3) m   beam reference-axis nodes in order along the beam (m >= 1)
    Returns ``(segment (p,) int, t (p,) in [0, 1], attach (p, 3) m)``: the attachment point is
    ``(1 - t) polyline[segment] + t polyline[segment + 1]`` (segment = 0, t = 0 when m == 1).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    pl = np.asarray(polyline, dtype=float).reshape(-1, 3)
    if pl.shape[0] == 1:
        z = np.zeros(pts.shape[0], dtype=int)
        return z, np.zeros(pts.shape[0]), np.repeat(pl, pts.shape[0], axis=0)
    ay, az = pl[:-1, 1], pl[:-1, 2]          # (m-1,) segment starts, y-z
    ey, ez = pl[1:, 1] - ay, pl[1:, 2] - az
    dd = ey * ey + ez * ez
    qy = pts[:, 1, None] - ay                # (p, m-1) from the segment starts
    qz = pts[:, 2, None] - az
    t = qy * ey
    t += qz * ez
    t /= np.where(dd > 0, dd, 1.0)
    np.clip(t, 0.0, 1.0, out=t)
    qy -= t * ey                             # from the nearest point of each segment
    qz -= t * ez
    qy *= qy
    qz *= qz
    qy += qz
    seg = np.argmin(qy, axis=1)
    tt = t[np.arange(pts.shape[0]), seg]
    attach = (1.0 - tt)[:, None] * pl[seg] + tt[:, None] * pl[seg + 1]
    return seg, tt, attach


def _interp_rotations(rot: np.ndarray, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Rotation matrices interpolated geodesically: R_a exp(t log(R_a^T R_b))."""
    rot = np.asarray(rot, dtype=float)
    if rot.shape[0] == 1:
        return np.repeat(rot, len(seg), axis=0)
    ra = Rotation.from_matrix(rot[seg])
    rb = Rotation.from_matrix(rot[np.minimum(seg + 1, rot.shape[0] - 1)])
    rel = (ra.inv() * rb).as_rotvec()
    return (ra * Rotation.from_rotvec(t[:, None] * rel)).as_matrix()


def deform_lattice(
    planforms: Planform | Sequence[Planform],
    axis_points: np.ndarray,
    displacement: np.ndarray,
    rotation: np.ndarray,
    grids: Sequence[SurfaceGrid] | None = None,
) -> Lattice:
    """Lattice on a deformed reference line: each chordwise section moves rigidly.

    planforms    : the undeformed planform(s) (they share the one reference line)
    axis_points  : (m, 3) m     undeformed reference-line (beam) nodes, in order along the beam
    displacement : (m, 3) m     node translations, global frame
    rotation     : (m, 3, 3) -  node rotation matrices (section orientation change), global frame
    grids        : optional undeformed :func:`planform_grid` of each planform (state
                   independent: pass them when deforming the same planforms many times)

    Every edge section of the box grid is attached (see :func:`attach_to_polyline`, using the
    section's twist-axis point) to a point ``a`` of the undeformed reference line; translation
    ``u(a)`` is interpolated linearly and rotation ``R(a)`` geodesically between the two
    neighbouring nodes, and each section point moves as ``X' = a + u(a) + R(a) (X - a)``.
    Bending, twist and the foreshortening of a strongly bent wing all follow from this.
    The box tags (strips, control surfaces) are those of the undeformed lattice.
    """
    pl = _as_list(planforms)
    axis_points = np.asarray(axis_points, dtype=float).reshape(-1, 3)
    u = np.asarray(displacement, dtype=float).reshape(-1, 3)
    rot = np.asarray(rotation, dtype=float).reshape(-1, 3, 3)
    if not (axis_points.shape[0] == u.shape[0] == rot.shape[0]):
        raise ValueError("axis_points, displacement and rotation need the same node count")
    if grids is None:
        grids = [planform_grid(p) for p in pl]
    elif len(grids) != len(pl):
        raise ValueError(f"{len(grids)} grids for {len(pl)} planforms")
    out = []
    for p, g in zip(pl, grids):
        seg, t, a = attach_to_polyline(g.axis_points, axis_points)
        if axis_points.shape[0] == 1:
            ua = np.repeat(u, len(seg), axis=0)
        else:
            ua = (1.0 - t)[:, None] * u[seg] + t[:, None] * u[seg + 1]
        ra = _interp_rotations(rot, seg, t)
        arm = g.points - a[:, None, :]
        new = a[:, None, :] + ua[:, None, :] + np.einsum("sij,scj->sci", ra, arm)
        out.append(SurfaceGrid(new, g.span_coordinate, g.control_surface, a + ua))
    return lattice_from_grid(out, pl)
