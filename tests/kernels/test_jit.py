import numba

from durer.kernels._jit import threads


def test_threads_sets_caps_and_restores_the_thread_count():
    before = numba.get_num_threads()
    with threads(1):
        assert numba.get_num_threads() == 1
        with threads(10**6):  # more than the cores numba started with: capped, not an error
            assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
        assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == before
    with threads(None):
        assert numba.get_num_threads() == before
