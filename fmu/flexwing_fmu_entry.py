"""The script of FlexWing.fmu (``resources/slavemodule.txt`` names it).

pythonfmu 0.7's binary imports it once and then executes its code again, in the module's
namespace, at every instantiation to find the slave class: this script only imports the class
from :mod:`flexwing_fmu_slave`, so that an instantiation makes no new class and no new code
objects (a class defined here would be made anew each time, and kept).  The binary also
releases one reference to this module's namespace per instantiation that it never took
(``Py_DECREF`` of the borrowed ``PyModule_GetDict``); each execution takes one, held in
``_NAMESPACE_REFERENCES``, so that the namespace outlives the instantiations (8 bytes each).
"""

from flexwing_fmu_slave import FlexWing  # noqa: F401

globals().setdefault("_NAMESPACE_REFERENCES", []).append(globals())
