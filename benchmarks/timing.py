"""Shared timing helper of the benchmark scripts (they print medians; nothing is asserted)."""
import statistics
import time


def median_ms(fn, repeat=15):
    """Median wall time of ``fn()`` over ``repeat`` calls after one warm-up call [ms].

    The warm-up lets numba load its on-disk cache (or compile) outside the timed calls.
    """
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)
