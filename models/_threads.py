"""One BLAS thread for the linear models' small dense matrices: the suite runs processes side by side instead."""

from __future__ import annotations

from functools import lru_cache

from threadpoolctl import ThreadpoolController


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    return ThreadpoolController()


def single_blas_thread():
    """Context manager: BLAS on one thread inside it. On the 2-core machine a second BLAS thread
    made the exponential collocation's 120 x 120 products 30 times slower (1.4 s against 0.04 s
    for the Fig. 4 ramp) whenever another process shared the cores; the matrices are too small
    to gain from threads."""
    return _controller().limit(limits=1, user_api="blas")
