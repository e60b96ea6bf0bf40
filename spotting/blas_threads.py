"""``blas_threads(n)``: temporarily limit the threads of the BLAS that numpy uses.

The spotting nets are small (44-wide matrices): BLAS threads never help them, and on a loaded
machine they hurt badly — measured here, full-batch backprop on 1 800 patterns took 17 ms per epoch
with the default threads on a busy 2-core machine and 1.9 ms with one thread. OpenBLAS reads
``OPENBLAS_NUM_THREADS`` only at import, so the count is set at run time through threadpoolctl
(which finds the BLAS numpy loaded — OpenBLAS, MKL or BLIS — and calls its own thread setter), and
the previous count is restored on exit. Where threadpoolctl finds no BLAS it does nothing.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from threadpoolctl import threadpool_limits


@contextlib.contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Run the body with at most ``n`` BLAS threads, then restore the previous count."""
    import numpy  # noqa: F401  (numpy's BLAS must be loaded for threadpoolctl to find it)

    with threadpool_limits(limits=n, user_api="blas"):
        yield
