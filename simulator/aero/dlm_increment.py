"""Incremental part D1 + D2 of the doublet-lattice normalwash: kernel points and evaluation.

The incremental (oscillatory minus steady) normalwash of a sending set of boxes on a receiving
set (Rodden, Taylor & McIntosh 1998; see :mod:`simulator.aero.dlm` for the method)::

    D1_ij + D2_ij = sum_m w1_m (K1_0 - K1 e^{-i w x0 / U}) + w2_m (K2_0 - K2 e^{-i w x0 / U})

at the kernel points eta_m of the doublet line of box j (quartic: eta = e (-1, -1/2, 0, 1/2,
1)), with w1, w2 the spanwise quadrature weights (:mod:`simulator.aero.dlm_weights`) times
c_j / (8 pi) T1 (T2) and Landahl's kernel functions by the exponential approximation of
:mod:`simulator.aero.dlm_kernel`.

* Set-up (:func:`_setup_part`, frequency independent, once per lattice and Mach number): the
  local frame of each (receiving, sending) pair, the planar test ``|zbar| <= 0.001 e``
  (Nastran, RTM 1998), the weights and, per kernel point, u1, r1 and the Mach terms of K1, K2,
  gathered into a planar and a non-planar :class:`_KernelGroup` of an :class:`_IncrementPart`.
* Evaluation (:func:`_eval_part`, per frequency): every kernel point with numpy in
  cache-sized chunks (real arithmetic, the exponentials by repeated squaring, the sums over
  the approximation terms as matrix-vector products, the phases of the sending points and
  receiving rows factored out, planar pairs without the non-planar terms).

Units: coordinates and distances in metres, ``wk = omega / U = 2 k / c_ref`` in 1/m; the
weights w1, w2 and D dimensionless (normalwash / U per unit dcp).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dlm_kernel import _ExpApprox
from .dlm_weights import _SCHEMES, kernel_weights
from .lattice import Lattice
from .options import KernelMethod


_PLANAR_TOL = 0.001        # |zbar| / e below which a pair is planar (Nastran, RTM 1998)


# --------------------------------------------------------------------------------------------
# Frequency-independent set-up
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _KernelGroup:
    """Kernel points of a set of (receiving, sending) pairs, frequency independent.

    pairs    : (p,) int     flat index r * ns + s of each pair
    r_idx    : (p,) int     receiving box (row) of each pair
    const    : (p,) float   steady part of the quartic approximation, sum_m w1 K1_0 + w2 K2_0
    per kernel point (npts p of them, pair-major; quartic eta = e (-1, -1/2, 0, 1/2, 1)):
      u, sgn, r1, f      |u1|, sign of u1 (+1 / -1), lateral distance [m], 1 - u/sqrt(1+u^2)
      g                  M r1 / (R sqrt(1+u^2))                         (Mach > 0 only)
      psi                x0 + r1 u1, the phase distance [m]              (Mach > 0 only)
      h, m1, m2          u/(1+u^2)^1.5 and Landahl's Mach terms of K2   (non-planar group)
      w1, w2             quadrature weight x c/(8 pi) x T1 (T2)
      wn1, wn2           2 [u1 < 0] w1, 2 [u1 < 0] w2
      sm                 index s * npts + m into the per-sending-point phase table
    """

    pairs: np.ndarray
    r_idx: np.ndarray
    const: np.ndarray
    u: np.ndarray
    sgn: np.ndarray
    r1: np.ndarray
    f: np.ndarray
    w1: np.ndarray
    wn1: np.ndarray
    sm: np.ndarray
    g: np.ndarray | None = None
    psi: np.ndarray | None = None
    h: np.ndarray | None = None
    m1: np.ndarray | None = None
    m2: np.ndarray | None = None
    w2: np.ndarray | None = None
    wn2: np.ndarray | None = None

    @property
    def nonplanar(self) -> bool:
        return self.w2 is not None


@dataclass(frozen=True)
class _IncrementPart:
    """Incremental D1 + D2 of one sending set on the receiving set (nr x ns)."""

    nr: int
    ns: int
    groups: tuple[_KernelGroup, ...]
    x_recv: np.ndarray          # (nr,) receiving x [m]
    x_send_pts: np.ndarray      # (ns*npts,) x of the sending kernel points [m]
    sign: float
    npts: int                   # kernel points per pair
    approx: _ExpApprox          # exponential approximation of the kernel integrals


def _dihedral(left, right):
    """Semi-width e, sin and cos of the dihedral, tan of the sweep of doublet lines."""
    dy = right[:, 1] - left[:, 1]
    dz = right[:, 2] - left[:, 2]
    e = 0.5 * np.hypot(dy, dz)
    return e, dz / (2.0 * e), dy / (2.0 * e), (right[:, 0] - left[:, 0]) / (2.0 * e)


def _kernel_points(xbar, ybar, zbar, e, tan_l, chord8, cos_sr, sin_sr, G1, G2, mach,
                   nonplanar, t_pts):
    """Frequency-independent kernel-point arrays of a set of pairs (1-D pair inputs)."""
    b2 = 1.0 - mach ** 2
    eta = e[:, None] * t_pts[None, :]
    yeta = ybar[:, None] - eta
    x0 = xbar[:, None] - eta * tan_l[:, None]
    r1sq = yeta * yeta + (zbar * zbar)[:, None]
    r1 = np.sqrt(r1sq)
    R = np.sqrt(x0 * x0 + b2 * r1sq)
    zero = r1 <= 1e-12 * np.maximum(e[:, None], np.abs(x0))
    anyzero = bool(zero.any())
    u1 = (mach * R - x0) / (b2 * (np.where(zero, 1.0, r1) if anyzero else r1))
    if anyzero:     # receiving point on the line of the doublet: K1 = -2 (x0 > 0) or 0
        u1[zero] = np.where(x0[zero] >= 0.0, -1.0, 1.0)
    neg = u1 < 0.0
    u = np.abs(u1)
    sq = np.sqrt(1.0 + u * u)
    f = 1.0 / (sq * (sq + u))
    if anyzero:
        u[zero] = 0.0
        f[zero] = 0.0
    w1 = G1 * (chord8 * cos_sr)[:, None]
    const = np.sum(w1 * (-1.0 - x0 / R), axis=1)
    out = dict(u=u.ravel(), sgn=np.where(neg, -1.0, 1.0).ravel(), r1=r1.ravel(), f=f.ravel(),
               w1=w1.ravel(), wn1=np.where(neg, 2.0 * w1, 0.0).ravel())
    if mach > 0.0:
        out["g"] = (mach * r1 / (R * sq)).ravel()
        out["psi"] = (x0 + r1 * u1).ravel()
    if nonplanar:
        sq3 = sq ** 3
        t2 = zbar[:, None] * (zbar[:, None] * cos_sr[:, None] + yeta * sin_sr[:, None])
        w2 = G2 * chord8[:, None] * t2
        const = const + np.sum(w2 * (2.0 + x0 * (2.0 + b2 * r1sq / (R * R)) / R), axis=1)
        out.update(
            h=(u / sq3).ravel(),
            m1=(mach ** 2 * r1sq / (R * R * sq)).ravel(),
            m2=(mach * r1 * (sq * sq * b2 * r1sq / (R * R) + 2.0 + mach * r1 * u1 / R)
                / (R * sq3)).ravel(),
            w2=w2.ravel(), wn2=np.where(neg, 2.0 * w2, 0.0).ravel())
    return const, out


_SETUP_ROWS = 40000     # pairs per set-up block


def _setup_part(recv: Lattice, send: Lattice, mach: float, sign: float,
                method: KernelMethod) -> _IncrementPart:
    sc = _SCHEMES[method]
    npts = sc.npts
    nr, ns = recv.n, send.n
    xr = recv.collocation
    _, sin_r, cos_r, _ = _dihedral(recv.doublet_left, recv.doublet_right)
    e, sin_s, cos_s, tan_l = _dihedral(send.doublet_left, send.doublet_right)
    xs = send.doublet
    chord8 = send.chord / (8.0 * np.pi)
    acc = {True: [], False: []}
    rows_per_block = max(1, _SETUP_ROWS // max(ns, 1))
    for r0 in range(0, nr, rows_per_block):
        r1_ = min(nr, r0 + rows_per_block)
        xbar = (xr[r0:r1_, None, 0] - xs[None, :, 0]).ravel()
        ysr = xr[r0:r1_, None, 1] - xs[None, :, 1]
        zsr = xr[r0:r1_, None, 2] - xs[None, :, 2]
        ybar = (ysr * cos_s + zsr * sin_s).ravel()
        zbar = (zsr * cos_s - ysr * sin_s).ravel()
        cos_sr = (cos_s[None, :] * cos_r[r0:r1_, None]
                  + sin_s[None, :] * sin_r[r0:r1_, None]).ravel()      # cos(g_s - g_r)
        sin_sr = (sin_s[None, :] * cos_r[r0:r1_, None]
                  - cos_s[None, :] * sin_r[r0:r1_, None]).ravel()      # sin(g_s - g_r)
        s_of = np.tile(np.arange(ns), r1_ - r0)
        ee = e[s_of]
        planar = np.abs(zbar) <= _PLANAR_TOL * ee
        pair0 = r0 * ns
        for is_planar in (True, False):
            sel = planar if is_planar else ~planar
            if not sel.any():
                continue
            if sel.all():
                sl = slice(None)
                idx = np.arange(pair0, pair0 + xbar.size)
            else:
                sl = np.flatnonzero(sel)
                idx = sl + pair0
            so = s_of[sl]
            G1, G2 = kernel_weights(ybar[sl], zbar[sl], ee[sl], planar[sl], method)
            const, pts = _kernel_points(xbar[sl], ybar[sl], zbar[sl], ee[sl], tan_l[so],
                                        chord8[so], cos_sr[sl], sin_sr[sl], G1, G2, mach,
                                        not is_planar, sc.t)
            pts["sm"] = (so[:, None] * npts + np.arange(npts)[None, :]).ravel()
            acc[is_planar].append((idx, const, pts))
    groups = []
    for is_planar in (True, False):
        blocks = acc[is_planar]
        if not blocks:
            continue
        pairs = np.concatenate([b[0] for b in blocks])
        const = np.concatenate([b[1] for b in blocks])
        keys = blocks[0][2].keys()
        pts = {k: np.concatenate([b[2][k] for b in blocks]) for k in keys}
        groups.append(_KernelGroup(pairs=pairs, r_idx=pairs // ns, const=const, **pts))
    eta = e[:, None] * sc.t[None, :]
    x_send_pts = (xs[:, 0][:, None] + eta * tan_l[:, None]).ravel()
    return _IncrementPart(nr, ns, tuple(groups), xr[:, 0].copy(), x_send_pts, sign, npts,
                          sc.approx)


# --------------------------------------------------------------------------------------------
# Frequency-dependent evaluation
# --------------------------------------------------------------------------------------------
_CHUNK = 6000   # kernel points per chunk (keeps the (12, chunk) work arrays in cache)


def _eval_group(grp: _KernelGroup, wk: float, mach: float, cos_pt: np.ndarray,
                sin_pt: np.ndarray, ph_recv: np.ndarray, out: np.ndarray, npts: int,
                ap: _ExpApprox) -> None:
    """Add the incremental D of the pairs of one group to ``out`` (flat, complex).

    Per kernel point, with kappa = wk r1, q = kappa^2 and the exponential sums
    A = sum c d, B = sum c d p, C = sum c d^2 p^2, F = sum c d^2 p  (c = a_n e^{-p_n u},
    d = 1/(p_n^2 + q)), and their u = 0 values:
      K1 e^{-i k x0} = e^{-i k psi} B1 - [u1<0] 2 Re I1(0) e^{-i k x0}
      K2 e^{-i k x0} = e^{-i k psi} B2 + [u1<0] 2 Re 3I2(0) e^{-i k x0}
      B1 = -g - sgn (f - q A) + i kappa B
      B2 = sgn (2f - h + q (u B + 2C - 2A)) + m2 + i kappa (u f - B - q (u A + 2F) + m1)
      Re I1(0) = 1 - q A(0),  Re 3I2(0) = 2 - 2 q^2 sum a d^2
    (k = wk = omega/U here) and, as P1 = -(K1 e^{-ikx0} - K1_0) T1, P2 likewise,
      D = const - sum_m e^{-ik psi} (w1 B1 + w2 B2)
          + e^{-ik x_r} sum_m e^{ik x_pt} (wn1 Re I1(0) - wn2 Re 3I2(0)).
    """
    nel = grp.u.size
    nonplanar = grp.nonplanar
    nt = ap.a.size
    a_, ap_, ap2_, p2_, p1 = ap.a, ap.a * ap.p, ap.a * ap.p2, ap.p2, ap.p[0]
    ones = np.ones(npts)
    step = (_CHUNK // npts) * npts
    E = np.empty((nt, step))
    d = np.empty((nt, step))
    tmp = np.empty((nt, step)) if nonplanar else None
    npair = nel // npts
    main_r = np.empty(npair)
    main_i = np.empty(npair)
    neg_r = np.empty(npair)
    neg_i = np.empty(npair)
    for a in range(0, nel, step):
        b = min(a + step, nel)
        m = b - a
        pa, pb = a // npts, b // npts
        Ec, dc = E[:, :m], d[:, :m]
        u = grp.u[a:b]
        kap = grp.r1[a:b] * wk
        q = kap * kap
        np.multiply(u, -p1, out=Ec[0])
        np.exp(Ec[0], out=Ec[0])
        if ap.doubling:                                 # e^{-p_n u}, p_{n+1} = 2 p_n
            for j in range(1, nt):
                np.multiply(Ec[j - 1], Ec[j - 1], out=Ec[j])
        else:                                           # p_n = n p_1
            for j in range(1, nt):
                np.multiply(Ec[j - 1], Ec[0], out=Ec[j])
        np.add(p2_[:, None], q[None, :], out=dc)
        np.reciprocal(dc, out=dc)
        a0 = a_ @ dc                                    # sum a d   (u = 0)
        if nonplanar:
            tc = tmp[:, :m]
            np.multiply(dc, dc, out=tc)
            ad2 = a_ @ tc                               # sum a d^2 (u = 0)
        np.multiply(Ec, dc, out=Ec)                     # e^{-pu} d
        sA = a_ @ Ec
        sB = ap_ @ Ec
        sgn, f = grp.sgn[a:b], grp.f[a:b]
        w1 = grp.w1[a:b]
        br = q * sA
        br -= f
        br *= sgn                                       # -sgn (f - q A)
        if mach > 0.0:
            br -= grp.g[a:b]
        mr = w1 * br
        mi = kap * sB
        mi *= w1
        negv = q * a0
        np.subtract(1.0, negv, out=negv)
        negv *= grp.wn1[a:b]
        if nonplanar:
            np.multiply(Ec, dc, out=Ec)                 # e^{-pu} d^2
            sC = ap2_ @ Ec
            sF = ap_ @ Ec
            r2 = 2.0 * f - grp.h[a:b] + q * (u * sB + 2.0 * (sC - sA))
            b2r = sgn * r2 + grp.m2[a:b]
            b2i = kap * (u * f - sB - q * (u * sA + 2.0 * sF) + grp.m1[a:b])
            w2 = grp.w2[a:b]
            mr += w2 * b2r
            mi += w2 * b2i
            negv -= grp.wn2[a:b] * (2.0 - 2.0 * (q * q) * ad2)
        if mach > 0.0:
            th = grp.psi[a:b] * wk
            c, s = np.cos(th), np.sin(th)
            # (mr + i mi) (c - i s)
            mr, mi = mr * c + mi * s, mi * c - mr * s
        main_r[pa:pb] = mr.reshape(-1, npts) @ ones
        main_i[pa:pb] = mi.reshape(-1, npts) @ ones
        sm = grp.sm[a:b]
        neg_r[pa:pb] = (negv * cos_pt[sm]).reshape(-1, npts) @ ones
        neg_i[pa:pb] = (negv * sin_pt[sm]).reshape(-1, npts) @ ones
    res = ph_recv[grp.r_idx] * (neg_r + 1j * neg_i)
    res += grp.const
    res -= main_r + 1j * main_i
    if grp.pairs.size == out.size:      # the group holds every pair, in order
        out += res
    else:
        out[grp.pairs] += res


def _eval_part(part: _IncrementPart, wk: float, mach: float) -> np.ndarray:
    out = np.zeros(part.nr * part.ns, dtype=complex)
    th = wk * part.x_send_pts
    cos_pt, sin_pt = np.cos(th), np.sin(th)
    ph_recv = np.exp(-1j * wk * part.x_recv)
    for grp in part.groups:
        _eval_group(grp, wk, mach, cos_pt, sin_pt, ph_recv, out, part.npts, part.approx)
    return out.reshape(part.nr, part.ns)
