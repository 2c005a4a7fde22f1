"""Time-domain flight model about a trim: the linear aeroelastic state space of a flight model
(structure, rigid body, Roger aerodynamic states) with elevon, thrust and convected vertical
gust inputs, integrated exactly between input breakpoints; for the nonlinear cases, the
nonlinear remainder (wing ROMs' stiffness beyond the tangent, large pitch attitude) integrated
by an exponential Runge-Kutta scheme with the linear part exact.

Runtime (numpy and scipy only): :mod:`.discretisation`, :mod:`.inputs`, :mod:`.model`,
:mod:`.simulation`, :mod:`.nonlinear`, :mod:`.exponential`, :mod:`.nonlinear_simulation`
(:func:`~.nonlinear_simulation.simulation` picks the integration from the tables),
:mod:`.tables_io`, :mod:`.gusts`.  Building the tables from an aircraft model (trims,
linearisation, gust forces, the nonlinear terms): :mod:`.assemble`.
"""
