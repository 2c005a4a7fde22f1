"""Shared lattices and constants of the aero tests.

The reference flying wing: span 4.80 m, area 1.345 m^2, mean chord c = S / b = 0.2802 m.
"""

import numpy as np

from simulator.aero.planform import Planform

SPAN = 4.80
C_REF = 1.345 / 4.80


def curved_wing(n_span: int, n_chord: int) -> Planform:
    """Flat wing bent up in a parabola: z = 0.2 (b/2) (y / (b/2))^2, tips 20 % of the semispan
    up; one station per box edge, so that the boxes follow the curve."""
    h = 0.5 * SPAN
    y = np.linspace(-h, h, n_span + 1)
    z = 0.2 * h * (y / h) ** 2
    le = np.c_[np.zeros_like(y), y, z]
    return Planform(le, np.full(y.size, C_REF), n_span=1, n_chord=n_chord)
