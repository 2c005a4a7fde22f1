"""Fixtures of the aero tests (lattices kept small: tests/aero runs in well under a minute)."""

import numpy as np
import pytest

from simulator.aero.planform import build_lattice, rectangular_wing

from .lattices import C_REF, SPAN, curved_wing


@pytest.fixture(scope="session")
def comparison_lattices():
    """The three side-by-side geometries: flat, 10 deg dihedral (V), curved; 30 x 4 boxes."""
    return {
        "flat": build_lattice(rectangular_wing(SPAN, C_REF, 30, 4)),
        "dihedral": build_lattice(rectangular_wing(SPAN, C_REF, 30, 4,
                                                   dihedral=np.radians(10.0))),
        "curved": build_lattice(curved_wing(30, 4)),
    }
