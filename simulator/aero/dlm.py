"""Oscillatory subsonic doublet lattice, non-planar, quartic kernel approximation.

Method (Albano & Rodden 1969; Rodden, Giesing & Kalman 1971; Rodden, Taylor & McIntosh 1998)
--------------------------------------------------------------------------------------------
Box j carries an acceleration-potential doublet line on its quarter chord, of strength
proportional to its pressure jump ``dcp_j``.  The normalwash at the collocation point of box i::

    w_i / U = sum_j D_ij dcp_j,        D = D0 + D1 + D2

* D0, the steady part, is the horseshoe vortex lattice (:mod:`simulator.aero.vlm`), as in
  Nastran and RTM 1998 (option ``steady=SteadyPart.KERNEL``: the steady kernel through the same
  spanwise polynomial instead, as Albano & Rodden 1969 and Blair's hand calculation);
* D1 (planar) and D2 (non-planar) are the *incremental* (oscillatory minus steady) parts::

      D1_ij = c_j / (8 pi) int_{-e}^{e} P1(eta) / ((ybar - eta)^2 + zbar^2)   d eta
      D2_ij = c_j / (8 pi) int_{-e}^{e} P2(eta) / ((ybar - eta)^2 + zbar^2)^2 d eta
      P1 = -(K1 exp(-i w x0 / U) - K1_0) T1,   P2 = -(K2 exp(-i w x0 / U) - K2_0) T2

  with Landahl's kernel functions K1, K2 (steady values K1_0, K2_0; Rodden et al. 1971),
  T1 = cos(g_s - g_r), T2 = zbar (zbar cos(g_s - g_r) + (ybar - eta) sin(g_s - g_r)) in the
  local frame (xbar, ybar, zbar) of the sending box (dihedral g_s, g_r of the receiving box),
  x0 = xbar - eta tan(sweep), c_j the box chord, e the half width of the doublet line in the
  y-z plane, and the kernel integrals I1, I2 by Desmarais' 12-term exponential approximation
  (kernel functions and integrals: :mod:`simulator.aero.dlm_kernel`).
* RTM 1998 quartic (default): P(eta) is interpolated by a quartic through eta = -e, -e/2, 0,
  e/2, e and integrated exactly against the two denominators (``KernelMethod.PARABOLIC``:
  the 1971 parabola through -e, 0, e with Laschka's 11-term approximation).  Here the kernel
  values enter through frequency-independent *quadrature weights* (the exact integrals of the
  Lagrange basis polynomials against the denominators), computed once per lattice and Mach
  number (:mod:`simulator.aero.dlm_weights`: closed form near the sending box, Gauss-Legendre
  quadrature away from it).  As in RTM/Nastran a pair is planar when ``|zbar| <= 0.001 e``:
  then the finite-part value of the planar integral is used and D2 = 0.

Conventions (those of Nastran and of DLR PanelAero ``DLM.calc_Qjjs``)
--------------------------------------------------------------------
* reduced frequency in the public API: Nastran's ``k = omega c_ref / (2 U)`` with the reference
  chord ``c_ref`` [m]; internally the kernel uses ``omega/U = 2 k / c_ref`` [1/m], which is
  PanelAero's "k".
* ``D`` = PanelAero's ``Ajj`` (induced normalwash / U per unit dcp);
* downwash ``w`` [-]: onset normal flow relative to the box, along the box normal, / U (the
  local angle of attack); for box motion ``u(x, t) = Re(u e^{i omega t})``:
  ``w = -(n . du/dx + i (2 k / c_ref) n . u)`` (see :mod:`simulator.aero.spline`);
* ``dcp`` [-]: pressure-coefficient jump, positive when the box force points along +normal;
* ``Qjj = -D^-1``: ``dcp = Qjj w`` (PanelAero's ``Qjj``; Nastran's ``AJJ^-1``);
* time dependence ``e^{+i omega t}``.

Speed
-----
All (receiving x sending x 5) kernel points are evaluated with numpy in cache-sized chunks
(:mod:`simulator.aero.dlm_increment`, which sets up and evaluates D1 + D2);
everything that does not depend on the frequency (distances, u1, the steady kernel, the
quadrature weights, the steady VLM part) is computed once in :func:`prepare_doublet_lattice`.
When the lattice is mirror symmetric about y = 0 (every box has an image box), only the
receiving boxes on one side are evaluated and the rest follows by symmetry,
``D[p(i), p(j)] = D[i, j]``; the inverse then splits into symmetric and antisymmetric halves.
A half lattice with an image (``symmetry=Symmetry.SYMMETRIC / ANTISYMMETRIC``) is also
available for symmetric / antisymmetric motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .dlm_increment import _IncrementPart, _eval_part, _setup_part
from .lattice import BYTES_PER_BOX_PAIR, MAX_BOXES, Lattice, mirror_lattice, mirror_permutation
from .options import KernelMethod, SteadyPart, Symmetry, check_option
from . import vlm

__all__ = [
    "DoubletLattice",
    "prepare_doublet_lattice",
    "normalwash_matrix",
    "downwash_to_pressure",
    "downwash_to_pressure_matrices",
]


@dataclass(frozen=True)
class DoubletLattice:
    """Frequency-independent doublet-lattice data of one lattice at one Mach number.

    lattice  : the lattice (the modelled half when ``symmetry`` is set)
    mach     : Mach number
    symmetry : None or a :class:`~simulator.aero.options.Symmetry` (image in y = 0)
    steady   : (nr, n) steady normalwash matrix D0 (vortex lattice) of the receiving rows
    rows     : (nr,) receiving boxes that are evaluated (all, or the y > 0 side of a
               mirror-symmetric lattice)
    mirror   : (n,) mirror permutation (box p[i] is the image of box i) or None
    parts    : incremental parts (the lattice, and its image with a symmetry plane)
    method   : :class:`~simulator.aero.options.KernelMethod`
    steady_part : :class:`~simulator.aero.options.SteadyPart` (see
               :func:`prepare_doublet_lattice`)
    """

    lattice: Lattice
    mach: float
    symmetry: Symmetry | None
    steady: np.ndarray
    rows: np.ndarray
    mirror: np.ndarray | None
    parts: tuple[_IncrementPart, ...]
    method: KernelMethod = KernelMethod.QUARTIC
    steady_part: SteadyPart = SteadyPart.VLM

    @property
    def n(self) -> int:
        return self.lattice.n


def prepare_doublet_lattice(lattice: Lattice, mach: float = 0.0,
                            symmetry: Symmetry | None = None, use_mirror: bool = True,
                            method: KernelMethod = KernelMethod.QUARTIC,
                            steady: SteadyPart = SteadyPart.VLM) -> DoubletLattice:
    """Set up everything that does not depend on the frequency.

    lattice    : boxes (the half y >= 0 when ``symmetry`` is given)
    mach       : subsonic Mach number
    symmetry   : None, ``Symmetry.SYMMETRIC`` or ``Symmetry.ANTISYMMETRIC``: image lattice in
                 y = 0 carrying the same / opposite pressure jumps (half model for symmetric /
                 antisymmetric motion)
    use_mirror : with ``symmetry=None``, exploit an exactly mirror-symmetric lattice: only the
                 receiving boxes with y > 0 are evaluated, the rest follows from
                 D[p(i), p(j)] = D[i, j]; the result equals the full evaluation
    method     : ``KernelMethod.QUARTIC`` (Rodden, Taylor & McIntosh 1998, Desmarais'
                 kernel-integral approximation; the default) or ``KernelMethod.PARABOLIC``
                 (Rodden, Giesing & Kalman 1971, Laschka's approximation; kept for comparisons
                 with older results)
    steady     : ``SteadyPart.VLM`` (steady part from the horseshoe vortex lattice, as Nastran
                 and RTM 1998; the default) or ``SteadyPart.KERNEL`` (the whole kernel, steady
                 part included,
                 through the same spanwise polynomial: Albano & Rodden 1969, and Blair's hand
                 calculation)
    Memory: about 15 float arrays of 5 n_rows n entries (~120 MB for 640 boxes, mirror); at
    most :data:`~simulator.aero.lattice.MAX_BOXES` boxes (ValueError otherwise).
    """
    if lattice.n > MAX_BOXES:
        raise ValueError(f"the doublet lattice takes at most {MAX_BOXES} boxes (about "
                         f"{BYTES_PER_BOX_PAIR / 1e3:g} kB x boxes^2 of memory), got {lattice.n}")
    if not 0.0 <= mach < 1.0:
        raise ValueError("subsonic Mach number required")
    check_option(symmetry, Symmetry, "symmetry", optional=True)
    check_option(method, KernelMethod, "method")
    check_option(steady, SteadyPart, "steady")
    perm = None
    rows = np.arange(lattice.n)
    if symmetry is None and use_mirror:
        perm = mirror_permutation(lattice)
        if perm is not None:
            rows = np.flatnonzero(lattice.collocation[:, 1] > 0.0)
            if rows.size * 2 != lattice.n or not np.all(lattice.collocation[perm[rows], 1] < 0):
                perm, rows = None, np.arange(lattice.n)
    recv = lattice if perm is None else lattice.subset(rows)
    parts = [_setup_part(recv, lattice, mach, 1.0, method)]
    if symmetry is not None:
        sign = symmetry.image_sign
        parts.append(_setup_part(recv, mirror_lattice(lattice), mach, sign, method))
    if steady is SteadyPart.VLM:
        d0 = vlm.normalwash_matrix(lattice, mach, symmetry, receivers=recv)
    else:
        # the polynomial approximation of the steady kernel: minus the "const" of the parts
        d0 = np.zeros((recv.n, lattice.n))
        for part in parts:
            flat = d0.reshape(-1)
            for grp in part.groups:
                flat[grp.pairs] -= part.sign * grp.const
    return DoubletLattice(lattice, float(mach), symmetry, d0, rows, perm, tuple(parts),
                          method, steady)


def normalwash_matrix(dl: DoubletLattice, k: float, c_ref: float) -> np.ndarray:
    """Normalwash matrix D (n, n) complex at reduced frequency ``k = omega c_ref / (2 U)``.

    ``w_ind / U = D dcp`` (PanelAero's ``Ajj``), steady vortex-lattice part included.
    """
    d_rows = _rows_matrix(dl, k, c_ref)
    if dl.mirror is None:
        return d_rows
    n = dl.n
    full = np.empty((n, n), dtype=complex)
    full[dl.rows] = d_rows
    full[dl.mirror[dl.rows]] = d_rows[:, dl.mirror]
    return full


def _rows_matrix(dl: DoubletLattice, k: float, c_ref: float) -> np.ndarray:
    d = dl.steady.astype(complex)
    if k == 0.0:
        return d
    wk = 2.0 * float(k) / float(c_ref)
    for part in dl.parts:
        d += part.sign * _eval_part(part, wk, dl.mach)
    return d


def _inv(a: np.ndarray) -> np.ndarray:
    return scipy.linalg.inv(a, overwrite_a=True, check_finite=False)


def downwash_to_pressure(dl: DoubletLattice, k: float, c_ref: float) -> np.ndarray:
    """``Qjj = -D^-1`` (n, n) complex: ``dcp = Qjj w`` at ``k = omega c_ref / (2 U)``.

    k = 0 gives the steady (vortex-lattice) matrix.  With a mirror-symmetric lattice the
    inverse is formed from the symmetric and antisymmetric halves (two n/2 inversions).
    """
    d_rows = _rows_matrix(dl, k, c_ref) if k != 0.0 else dl.steady.copy()
    if dl.mirror is None:
        return -_inv(d_rows).astype(complex, copy=False)
    # mirror-symmetric lattice: D = [[a, b], [b, a]] on (rows, mirror(rows))
    rows, mrows = dl.rows, dl.mirror[dl.rows]
    a = d_rows[:, rows]
    b = d_rows[:, mrows]
    s_inv = _inv(a + b)
    a_inv = _inv(a - b)
    q_same = -0.5 * (s_inv + a_inv)
    q_cross = -0.5 * (s_inv - a_inv)
    n = dl.n
    q = np.empty((n, n), dtype=complex)
    q[np.ix_(rows, rows)] = q_same
    q[np.ix_(mrows, mrows)] = q_same
    q[np.ix_(rows, mrows)] = q_cross
    q[np.ix_(mrows, rows)] = q_cross
    return q


def downwash_to_pressure_matrices(lattice: Lattice, mach: float, reduced_frequencies,
                                  c_ref: float, symmetry: Symmetry | None = None,
                                  use_mirror: bool = True,
                                  method: KernelMethod = KernelMethod.QUARTIC,
                                  steady: SteadyPart = SteadyPart.VLM) -> np.ndarray:
    """``Qjj`` (nk, n, n) at the reduced frequencies ``k = omega c_ref / (2 U)``.

    The frequency-independent part is set up once (:func:`prepare_doublet_lattice`).
    """
    dl = prepare_doublet_lattice(lattice, mach, symmetry, use_mirror, method, steady)
    ks = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
    return np.stack([downwash_to_pressure(dl, k, c_ref) for k in ks])
