"""Geometrically nonlinear modal reduced-order model of a clamped wing (seed paper section 2.1).

    M q'' + E1 q + E2 m2(q) + E3 m3(q) = F(q)

* :mod:`.polynomial` -- unique-monomial storage of the quadratic/cubic stiffness, fast force and
  analytic tangent;
* :mod:`.regression` -- least-squares identification (Eq. 6) and the enforced-displacement STEP;
* :mod:`.basis` -- truncated linear modes (decoupled Ritz or coupled eigenmodes) plus spanwise foreshortening modes;
* :mod:`.rotations` -- rotation kinematics (inextensible finite-rotation map of the basis);
* :mod:`.model` -- :class:`NonlinearROM` (statics, tangent, recovery, strain energy);
* :mod:`.loads` -- modal loads of follower and dead nodal loads (conjugate for a conservative ROM);
* :mod:`.energy`, :mod:`.condensation` -- the conservative (strain-energy) identification;
* :mod:`.identify` -- identification from nonlinear FE statics under follower test loads (Eq. 7);
* :mod:`.response`, :mod:`.validation` -- tip measures and ROM-vs-FE comparisons;
* :mod:`.io` -- versioned ``.npz`` storage.
"""

from .identify import IdentificationSettings, Identification, fit_rom, identify_rom
from .io import load_rom, model_hash, save_rom
from .model import NonlinearROM, RomMetadata, RomNonConvergenceError, follower_modal_load

__all__ = [
    "IdentificationSettings",
    "Identification",
    "NonlinearROM",
    "RomMetadata",
    "RomNonConvergenceError",
    "fit_rom",
    "follower_modal_load",
    "identify_rom",
    "load_rom",
    "model_hash",
    "save_rom",
]
