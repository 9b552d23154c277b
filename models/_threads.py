"""One BLAS thread for the linear models' small dense matrices: the suite runs processes side by side instead."""

from __future__ import annotations

from functools import lru_cache

from threadpoolctl import ThreadpoolController


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    return ThreadpoolController()


def single_blas_thread():
    """Context manager: BLAS on one thread inside it. The matrices are too small to gain from
    threads, and a second BLAS thread slowed the exponential collocation's products down many
    times whenever another process shared the cores (the suite runs processes side by side)."""
    return _controller().limit(limits=1, user_api="blas")
