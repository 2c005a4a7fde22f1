"""One BLAS thread while a time-domain simulation steps.

A step of the time-domain model is a handful of matrix-vector products of a few hundred rows
(:mod:`~simulator.timesim.exponential`, :mod:`~simulator.timesim.discretisation`).  OpenBLAS
splits a product of that size over all its threads, and waking and synchronising them costs more
than the product: on two cores the nonlinear flying wing steps about twice as fast with one
thread (``benchmarks/realtime.py`` prints both).  :func:`single_blas_thread` sets every BLAS
library that threadpoolctl finds to one thread and puts back the count it found on leaving, so
that the host of the FMU (the same process) keeps its own setting between steps.  Without
threadpoolctl it does nothing.

The count is process-wide: a thread of the host that calls BLAS while a step runs gets one
thread too.
"""

from __future__ import annotations

__all__ = ["single_blas_thread"]

_controllers: list | None = None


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


class _SingleBlasThread:
    """Context in which the BLAS libraries of the process use one thread (reentrant: an inner
    one finds one thread and changes nothing)."""

    __slots__ = ("_changed",)

    def __enter__(self):
        changed = []
        for c in _controllers if _controllers is not None else _blas_controllers():
            n = c.get_num_threads()
            if n is not None and n > 1:
                c.set_num_threads(1)
                changed.append((c, n))
        self._changed = changed
        return self

    def __exit__(self, *exc):
        for c, n in self._changed:
            c.set_num_threads(n)
        return False


def single_blas_thread() -> _SingleBlasThread:
    """Context in which the BLAS libraries of the process use one thread."""
    return _SingleBlasThread()
