"""The time integration's BLAS-thread section (simulator.timesim.blas_threads): one thread
inside, the process's own count restored after (the FMU's host keeps its setting)."""

import pytest

threadpoolctl = pytest.importorskip("threadpoolctl")

from simulator.timesim.blas_threads import _blas_controllers, single_blas_thread  # noqa: E402


def test_one_thread_inside_and_the_count_restored():
    controllers = _blas_controllers()
    assert controllers, "numpy's BLAS is not visible to threadpoolctl"
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        before = [c.get_num_threads() for c in controllers]
        assert max(before) == 2
        with single_blas_thread():
            assert [c.get_num_threads() for c in controllers] == [1] * len(controllers)
            with single_blas_thread():          # nested: still one, and the outer restores
                assert [c.get_num_threads() for c in controllers] == [1] * len(controllers)
            assert [c.get_num_threads() for c in controllers] == [1] * len(controllers)
        assert [c.get_num_threads() for c in controllers] == before
        with pytest.raises(RuntimeError):       # restored when the section fails too
            with single_blas_thread():
                raise RuntimeError
        assert [c.get_num_threads() for c in controllers] == before
