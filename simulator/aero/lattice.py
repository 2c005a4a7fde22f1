"""Aerodynamic box lattice: geometry of the vortex- and doublet-lattice boxes.

Frame and units
---------------
Nastran aerodynamic frame: x aft (downstream, the free stream blows along +x), y starboard,
z up.  Lengths in metres, angles in radians.

Box corner order (the same as Nastran CAERO1 and DLR PanelAero)::

            4 o---------o 3        corner 1: leading edge,  "left" side edge
              |  l   j  |          corner 2: trailing edge, "left" side edge
      u -->   |         |          corner 3: trailing edge, "right" side edge
              |         |          corner 4: leading edge,  "right" side edge
            1 o---------o 2
        y
        |                          "left" -> "right" runs along +y on a wing, so that the box
        o--- x                     normal (corner 3 - corner 1) x (corner 4 - corner 2) points up.

Points of a box (PanelAero's names in brackets)

* doublet line / bound vortex: the quarter-chord line from ``doublet_left`` [offset_P1] to
  ``doublet_right`` [offset_P3];
* ``doublet`` point [offset_l]: the middle of that line.  It is also the **load point**: the box
  force q * dcp * area * normal acts there;
* ``collocation`` point [offset_j]: three-quarter chord at mid-span, where the downwash is
  imposed.

Boxes are numbered strip by strip (outer loop spanwise, inner loop chordwise from the leading
edge), as in Nastran.

Lifting surfaces described by spanwise stations (:class:`~simulator.aero.planform.Planform`),
their box grids and the undeformed and deformed lattices built from them are in
:mod:`simulator.aero.planform`; this module holds the lattice itself and the operations on
whole lattices (merging, the y = 0 mirror image and mirror symmetry, PanelAero's aerogrid).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

__all__ = [
    "MAX_BOXES",
    "Lattice",
    "merge_lattices",
    "mirror_lattice",
    "mirror_permutation",
    "mirror_halves",
    "panelaero_aerogrid",
]

# Most boxes of a lattice the vortex and doublet lattices take. The doublet lattice's memory grows
# with the square of the box count n: a complex n x n normalwash and pressure matrix (16 n^2 bytes
# each) per reduced frequency -- the stability study keeps its 15 -- and the frequency-independent
# kernel set-up (5 kernel points of every box pair, twice for a half lattice with its mirror
# image); measured 0.65 to 1.2 kB x n^2 in all (1.2 kB: a cantilever's half lattice with its
# image), so 3000 boxes take up to 11 GB, half the memory of the machines the project runs on
# (23 GB), and minutes per lattice.  An aircraft model's lattices are held to it where they are
# made (:func:`simulator.aero.aircraft_planforms.check_lattice_size`), the doublet lattice of any
# lattice by :func:`simulator.aero.dlm.prepare_doublet_lattice`.
MAX_BOXES = 3000
BYTES_PER_BOX_PAIR = 1200


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0.0, n, 1.0)


@dataclass(frozen=True)
class Lattice:
    """A set of quadrilateral aerodynamic boxes (vortex/doublet lattice).

    Inputs
    ------
    corners         : (n, 4, 3) m   corner points, order 1..4 as in the module docstring
    surface_id      : (n,) int      lifting surface each box belongs to
    control_surface : (n,) int      index into ``control_surface_names``, -1 = no control surface
    strip           : (n,) int      spanwise strip index (unique over the whole lattice)
    chordwise       : (n,) int      chordwise index within the strip, 0 at the leading edge
    control_surface_names : tuple[str, ...]

    Derived (computed on construction)
    ----------------------------------
    doublet_left, doublet_right : (n, 3) m  ends of the quarter-chord doublet line / bound vortex
    doublet                     : (n, 3) m  mid-point of the doublet line; also the load point
    collocation                 : (n, 3) m  three-quarter chord, mid-span
    normal                      : (n, 3) -  unit normal, (c3 - c1) x (c4 - c2) normalised
    area                        : (n,) m^2  area of the (possibly warped) quadrilateral
    chord                       : (n,) m    length of the mid-span chord line of the box
    span_width                  : (n,) m    length of the doublet line projected on the y-z plane
                                            (2 e of the doublet-lattice method)
    """

    corners: np.ndarray
    surface_id: np.ndarray
    control_surface: np.ndarray
    strip: np.ndarray
    chordwise: np.ndarray
    control_surface_names: tuple[str, ...] = ()
    doublet_left: np.ndarray = field(init=False, repr=False)
    doublet_right: np.ndarray = field(init=False, repr=False)
    doublet: np.ndarray = field(init=False, repr=False)
    collocation: np.ndarray = field(init=False, repr=False)
    normal: np.ndarray = field(init=False, repr=False)
    area: np.ndarray = field(init=False, repr=False)
    chord: np.ndarray = field(init=False, repr=False)
    span_width: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c = np.array(self.corners, dtype=float)
        if c.ndim != 3 or c.shape[1:] != (4, 3):
            raise ValueError(f"corners must be (n, 4, 3), got {c.shape}")
        n = c.shape[0]
        setter = object.__setattr__
        setter(self, "corners", c)
        for name in ("surface_id", "control_surface", "strip", "chordwise"):
            a = np.asarray(getattr(self, name), dtype=int).reshape(-1)
            if a.shape != (n,):
                raise ValueError(f"{name} must have shape ({n},), got {a.shape}")
            setter(self, name, a)
        setter(self, "control_surface_names", tuple(self.control_surface_names))
        c1, c2, c3, c4 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        left = c1 + 0.25 * (c2 - c1)
        right = c4 + 0.25 * (c3 - c4)
        colloc = 0.5 * ((c1 + 0.75 * (c2 - c1)) + (c4 + 0.75 * (c3 - c4)))
        cross = np.cross(c3 - c1, c4 - c2)
        area = 0.5 * np.linalg.norm(cross, axis=1)
        if np.any(area <= 0.0):
            raise ValueError("degenerate box (zero area)")
        chord = np.linalg.norm(0.5 * (c2 + c3) - 0.5 * (c1 + c4), axis=1)
        width = np.hypot(right[:, 1] - left[:, 1], right[:, 2] - left[:, 2])
        for name, val in (
            ("doublet_left", left),
            ("doublet_right", right),
            ("doublet", 0.5 * (left + right)),
            ("collocation", colloc),
            ("normal", _unit(cross)),
            ("area", area),
            ("chord", chord),
            ("span_width", width),
        ):
            val.setflags(write=False)
            setter(self, name, val)

    @property
    def n(self) -> int:
        """Number of boxes."""
        return int(self.corners.shape[0])

    @property
    def load_point(self) -> np.ndarray:
        """(n, 3) m  point where the box force acts (the doublet point, quarter chord)."""
        return self.doublet

    @property
    def centre(self) -> np.ndarray:
        """(n, 3) m  mean of the four corners."""
        return self.corners.mean(axis=1)

    def subset(self, index: np.ndarray) -> "Lattice":
        """Lattice of the boxes ``index`` (boolean mask or integer indices), tags kept."""
        idx = np.arange(self.n)[index]
        return Lattice(
            self.corners[idx],
            self.surface_id[idx],
            self.control_surface[idx],
            self.strip[idx],
            self.chordwise[idx],
            self.control_surface_names,
        )


def merge_lattices(lattices: Sequence[Lattice]) -> Lattice:
    """Concatenate lattices (strip indices offset, control-surface indices renumbered)."""
    corners, sid, csf, strip, chordw, names = [], [], [], [], [], []
    s0 = 0
    for lat in lattices:
        corners.append(lat.corners)
        sid.append(lat.surface_id)
        csf.append(np.where(lat.control_surface >= 0, lat.control_surface + len(names), -1))
        names.extend(lat.control_surface_names)
        strip.append(lat.strip + s0)
        chordw.append(lat.chordwise)
        s0 += int(lat.strip.max()) + 1 if lat.n else 0
    return Lattice(np.concatenate(corners), np.concatenate(sid), np.concatenate(csf),
                   np.concatenate(strip), np.concatenate(chordw), tuple(names))


def mirror_lattice(lattice: Lattice) -> Lattice:
    """Mirror image in the plane y = 0, corner order kept valid (1<->4, 2<->3).

    The image box of a box with normal (nx, ny, nz) has normal (nx, -ny, nz): the image of a
    symmetric load has the same pressure jump on the image box.
    """
    c = lattice.corners.copy()
    c[:, :, 1] *= -1.0
    c = c[:, [3, 2, 1, 0], :]
    return Lattice(c, lattice.surface_id, lattice.control_surface, lattice.strip,
                   lattice.chordwise, lattice.control_surface_names)


def mirror_permutation(lattice: Lattice, rtol: float = 1e-9) -> np.ndarray | None:
    """Permutation ``p`` with box ``p[i]`` the y=0 mirror image of box ``i``, or None.

    None when the lattice is not mirror symmetric (to ``rtol`` times the lattice size) or a box
    is its own image (a box across the symmetry plane).  Used to halve the doublet-lattice work
    on symmetric lattices.
    """
    from scipy.spatial import cKDTree

    n = lattice.n
    if n == 0:
        return None
    img = mirror_lattice(lattice)
    scale = float(np.max(np.abs(lattice.corners))) or 1.0
    dist, perm = cKDTree(lattice.corners.reshape(n, -1)).query(img.corners.reshape(n, -1))
    if np.max(dist) > rtol * scale:
        return None
    perm = np.asarray(perm, dtype=int)
    ident = np.arange(n)
    if np.any(perm == ident) or not np.array_equal(perm[perm], ident):
        return None
    return perm


def mirror_halves(lattice: Lattice, rtol: float = 1e-9) -> tuple[np.ndarray, np.ndarray] | None:
    """``(rows, images)``: the boxes with collocation y > 0 and their y = 0 mirror images, or
    None when the lattice is not its own mirror image to ``rtol`` (see
    :func:`mirror_permutation`) or does not split into two such halves.  On such a lattice
    ``D[images][:, images] = D[rows][:, rows]`` and ``D[images][:, rows] = D[rows][:, images]``
    for the steady and the oscillatory normalwash matrices."""
    perm = mirror_permutation(lattice, rtol)
    if perm is None:
        return None
    rows = np.flatnonzero(lattice.collocation[:, 1] > 0.0)
    if rows.size * 2 != lattice.n or not np.all(lattice.collocation[perm[rows], 1] < 0.0):
        return None
    return rows, perm[rows]


def panelaero_aerogrid(lattice: Lattice) -> dict:
    """The lattice as DLR PanelAero's ``aerogrid`` dict (for side-by-side comparisons).

    Keys: offset_P1/offset_P3 (doublet-line ends), offset_l (doublet point), offset_j
    (collocation point), offset_k (box centre), N (normals), A (areas), l (chords), n.
    """
    return {
        "offset_P1": lattice.doublet_left.copy(),
        "offset_P3": lattice.doublet_right.copy(),
        "offset_l": lattice.doublet.copy(),
        "offset_j": lattice.collocation.copy(),
        "offset_k": lattice.centre.copy(),
        "N": lattice.normal.copy(),
        "A": lattice.area.copy(),
        "l": lattice.chord.copy(),
        "n": lattice.n,
    }
