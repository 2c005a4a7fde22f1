"""Typed options of the aerodynamics package (no magic strings).

Every choice a function of :mod:`simulator.aero` offers is a member of one of these enums; a
string or any other type is rejected with a ``TypeError`` that names the argument and lists the
allowed members.  The member values are the lower-case names a configuration file would use, so
that a reader converts them at the user edge with ``Symmetry("symmetric")`` (which raises
``ValueError`` for an unknown name).

* :class:`Symmetry`: ``SYMMETRIC``, ``ANTISYMMETRIC``; ``None`` = no symmetry plane
  (vlm, dlm, gaf)
* :class:`KernelMethod`: ``QUARTIC`` (RTM 1998, default), ``PARABOLIC`` (Rodden et al. 1971)
  (dlm, dlm_weights, gaf)
* :class:`KernelApproximation`: ``DESMARAIS`` (12 terms), ``LASCHKA`` (11 terms) (dlm_kernel)
* :class:`SteadyPart`: ``VLM`` (default), ``KERNEL`` (dlm)
* :class:`Spacing`: ``UNIFORM``, ``COSINE`` (planform)
* :class:`SplineInterpolation`: ``LINEAR`` (default), ``NEAREST`` (spline)
* :class:`LoadMethod`: ``PRESSURE`` (default), ``KUTTA_JOUKOWSKI`` (vlm)
* :class:`RigidBodyDof`: ``X``, ``Y``, ``Z``, ``ROLL``, ``PITCH``, ``YAW`` (spline)
"""

from __future__ import annotations

from enum import Enum
from typing import TypeVar

__all__ = [
    "Symmetry",
    "KernelMethod",
    "KernelApproximation",
    "SteadyPart",
    "Spacing",
    "SplineInterpolation",
    "LoadMethod",
    "RigidBodyDof",
    "check_option",
]


class Symmetry(Enum):
    """Symmetry plane y = 0 of a half lattice: its image half carries the mirrored
    (``SYMMETRIC``) or the opposite (``ANTISYMMETRIC``) pressure jumps.  ``None`` where a
    function takes a ``Symmetry`` means the lattice as given, without an image."""

    SYMMETRIC = "symmetric"
    ANTISYMMETRIC = "antisymmetric"

    @property
    def image_sign(self) -> float:
        """+1 (symmetric) or -1 (antisymmetric): factor of the image half's influence."""
        return 1.0 if self is Symmetry.SYMMETRIC else -1.0


class KernelMethod(Enum):
    """Spanwise approximation of the doublet-lattice kernel along each doublet line."""

    QUARTIC = "quartic"        # Rodden, Taylor & McIntosh 1998, Desmarais' integrals (default)
    PARABOLIC = "parabolic"    # Rodden, Giesing & Kalman 1971, Laschka's integrals


class KernelApproximation(Enum):
    """Exponential approximation of 1 - u / sqrt(1 + u^2) in Landahl's kernel integrals."""

    DESMARAIS = "desmarais"    # 12 terms (Desmarais 1982; RTM 1998)
    LASCHKA = "laschka"        # 11 terms (Laschka 1963; Rodden et al. 1971)


class SteadyPart(Enum):
    """Steady part D0 of the doublet-lattice normalwash matrix."""

    VLM = "vlm"                # horseshoe vortex lattice (Nastran, RTM 1998; default)
    KERNEL = "kernel"          # the steady kernel through the spanwise polynomial (Albano &
                               # Rodden 1969, Blair's hand calculation)


class Spacing(Enum):
    """Distribution of box edges over a planform segment or over the chord."""

    UNIFORM = "uniform"
    COSINE = "cosine"          # clustered towards both ends (edges, hinge lines)


class SplineInterpolation(Enum):
    """How the section motion at a box's attachment point follows the beam nodes."""

    LINEAR = "linear"          # linear between the two neighbouring nodes
    NEAREST = "nearest"        # the nearest node's motion


class LoadMethod(Enum):
    """Box forces of the steady vortex lattice."""

    PRESSURE = "pressure"                  # q dcp A n on the (deformed) box
    KUTTA_JOUKOWSKI = "kutta_joukowski"    # rho U x Gamma l on the bound segment


class RigidBodyDof(Enum):
    """Unit rigid-body motions in the aero frame (x aft, y starboard, z up)."""

    X = "x"                    # translation along +x [m]
    Y = "y"                    # translation along +y [m]
    Z = "z"                    # translation along +z (heave, up) [m]
    ROLL = "roll"              # rotation about +x [rad]
    PITCH = "pitch"            # rotation about +y [rad], nose up
    YAW = "yaw"                # rotation about +z [rad]

    @property
    def index(self) -> int:
        """Position in (ux, uy, uz, rx, ry, rz)."""
        return _RIGID_ORDER.index(self)


_RIGID_ORDER = tuple(RigidBodyDof)

E = TypeVar("E", bound=Enum)


def check_option(value, kind: type[E], name: str, *, optional: bool = False) -> E | None:
    """``value`` if it is a member of the enum ``kind`` (or ``None`` when ``optional``), else
    ``TypeError`` naming the argument ``name`` and the allowed values."""
    if isinstance(value, kind) or (optional and value is None):
        return value
    allowed = ", ".join(f"{kind.__name__}.{m.name}" for m in kind)
    if optional:
        allowed += " or None"
    hint = ""
    if isinstance(value, str) and value in {m.value for m in kind}:
        hint = f" (convert a configuration string with {kind.__name__}({value!r}))"
    raise TypeError(f"{name} must be one of {allowed}; got {value!r} of type "
                    f"{type(value).__name__}{hint}")
