"""Lattice aerodynamics: vortex lattice (steady) and doublet lattice (oscillatory).

Modules (data flow: planform -> lattice -> AIC -> spline -> GAF -> RFA)

* :mod:`~simulator.aero.planform` lifting surfaces: :class:`Planform` -> box grid -> lattice,
  deformed lattices on the beam reference line
* :mod:`~simulator.aero.lattice`  boxes: :class:`Lattice`, merging, y = 0 mirror symmetry
* :mod:`~simulator.aero.vlm`      steady horseshoe vortex lattice, Prandtl-Glauert, steady loads
* :mod:`~simulator.aero.dlm`      oscillatory doublet lattice (RTM 1998 quartic, non-planar);
  its kernel functions and integrals (:mod:`~simulator.aero.dlm_kernel`), spanwise quadrature
  weights (:mod:`~simulator.aero.dlm_weights`) and incremental part D1 + D2 at the kernel
  points (:mod:`~simulator.aero.dlm_increment`)
* :mod:`~simulator.aero.spline`   beam spline (rigid arms), box motions, downwash, nodal loads
* :mod:`~simulator.aero.gaf`      generalised aerodynamic forces Q(k)
* :mod:`~simulator.aero.rfa`      Roger rational function approximation, aero states
* :mod:`~simulator.aero.options`  typed options (enums): Symmetry, KernelMethod,
  KernelApproximation, SteadyPart, Spacing, SplineInterpolation, LoadMethod, RigidBodyDof
* :mod:`~simulator.aero.aircraft_planforms`, :mod:`~simulator.aero.air_loads`  an aircraft
  model's lattice; steady loads of the deformed aircraft on its beam nodes

Conventions (Nastran's, shared with DLR PanelAero)

* frame x aft (free stream along +x), y starboard, z up; SI units, radians;
* box corners 1 (LE, left), 2 (TE, left), 3 (TE, right), 4 (LE, right), "left -> right" so
  that the normal (c3 - c1) x (c4 - c2) points up; doublet line / bound vortex on the quarter
  chord, collocation point at three-quarter chord mid-span, load point on the doublet line;
* reduced frequency ``k = omega c_ref / (2 U)`` (PanelAero's k is omega / U = 2 k / c_ref);
* downwash ``w`` = onset normal flow / U (local angle of attack),
  ``w = -(n . du/dx + i (2k/c_ref) n . u)``; ``dcp = Qjj w``, ``Qjj = -D^-1`` with D the
  normalwash matrix (PanelAero's Ajj); box force ``q dcp A n``; time dependence e^{i omega t}.

Options are enum members (:mod:`~simulator.aero.options`, re-exported here), never strings.
"""

from simulator.aero.options import (  # noqa: F401  (re-exported)
    KernelApproximation,
    KernelMethod,
    LoadMethod,
    RigidBodyDof,
    Spacing,
    SplineInterpolation,
    SteadyPart,
    Symmetry,
)
