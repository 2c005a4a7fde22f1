"""One BLAS thread while a time-domain simulation steps.

A step of the time-domain model is a handful of matrix-vector products of a few hundred rows
(:mod:`~simulator.timesim.exponential`, :mod:`~simulator.timesim.discretisation`).  OpenBLAS
splits a product of that size over all its threads, and waking and synchronising them costs more
than the product: on two cores the nonlinear flying wing steps about twice as fast with one
thread (``benchmarks/realtime.py`` prints both).  :func:`single_blas_thread` sets every BLAS
library that threadpoolctl finds to one thread and puts back the count it found on leaving, so
that the host of the FMU (the same process) keeps its own setting between steps.  Without
threadpoolctl it does nothing.

The section is entered once per step, so it reads and sets an OpenBLAS library's thread count
through the library's own ``openblas_get_num_threads`` / ``openblas_set_num_threads`` (looked up
once, with the symbol prefixes and suffixes of threadpoolctl's controller): about 0.2 us a call,
where threadpoolctl's ``get_num_threads`` / ``set_num_threads`` cost 1-2 us each in Python.
Other libraries (MKL, BLIS, an OpenMP-threaded OpenBLAS) go through threadpoolctl.

The count is process-wide: a thread of the host that calls BLAS while a step runs gets one
thread too.
"""

from __future__ import annotations

__all__ = ["single_blas_thread"]

_controllers: list | None = None
_switches: list | None = None


def _blas_controllers() -> list:
    """threadpoolctl's controllers of numpy's and scipy's BLAS libraries (found once, after
    importing both; [] without threadpoolctl or when it cannot inspect the process)."""
    global _controllers
    if _controllers is None:
        try:
            import numpy  # noqa: F401 -- their BLAS libraries loaded before the search
            import scipy.linalg  # noqa: F401
            from threadpoolctl import ThreadpoolController

            _controllers = [c for c in ThreadpoolController().lib_controllers if c.user_api == "blas"]
        except Exception:              # noqa: BLE001 -- a missing or failing inspector: leave BLAS alone
            _controllers = []
    return _controllers


def _openblas_switch(controller):
    """(get, set) of an OpenBLAS controller's library, called directly through ctypes; None
    when it is not a pthreads-threaded OpenBLAS or the functions are not found."""
    import ctypes

    if controller.internal_api != "openblas" or getattr(controller, "threading_layer", None) == "openmp":
        return None
    for prefix in ("", "scipy_"):
        for suffix in ("", "64_", "_64"):
            get = getattr(controller.dynlib, f"{prefix}openblas_get_num_threads{suffix}", None)
            put = getattr(controller.dynlib, f"{prefix}openblas_set_num_threads{suffix}", None)
            if get is not None and put is not None:
                get.argtypes, get.restype = (), ctypes.c_int
                put.argtypes, put.restype = (ctypes.c_int,), None
                return get, put
    return None


def _blas_switches() -> list:
    """(get, set) of every BLAS library's thread count, found once: the library's own functions
    for OpenBLAS, else threadpoolctl's controller methods."""
    global _switches
    if _switches is None:
        switches = []
        for c in _blas_controllers():
            try:
                switches.append(_openblas_switch(c) or (c.get_num_threads, c.set_num_threads))
            except Exception:          # noqa: BLE001 -- an unusual library: threadpoolctl's methods
                switches.append((c.get_num_threads, c.set_num_threads))
        _switches = switches
    return _switches


class _SingleBlasThread:
    """Context in which the BLAS libraries of the process use one thread (reentrant: an inner
    one finds one thread and changes nothing)."""

    __slots__ = ("_changed",)

    def __enter__(self):
        changed = []
        for get, put in _switches if _switches is not None else _blas_switches():
            n = get()
            if n is not None and n > 1:
                put(1)
                changed.append((put, n))
        self._changed = changed
        return self

    def __exit__(self, *exc):
        for put, n in self._changed:
            put(n)
        return False


def single_blas_thread() -> _SingleBlasThread:
    """Context in which the BLAS libraries of the process use one thread."""
    return _SingleBlasThread()
