"""``blas_threads(n)``: temporarily limit the threads of the OpenBLAS that numpy uses.

The spotting nets are small (44-wide matrices): BLAS threads never help them, and on a loaded
machine they hurt badly — measured here, full-batch backprop on 1 800 patterns took 17 ms per epoch
with the default threads on a busy 2-core machine and 1.9 ms with one thread. OpenBLAS reads
``OPENBLAS_NUM_THREADS`` only at import, so this calls its ``*_set_num_threads`` entry point through
ctypes, and restores the previous count on exit. Where no OpenBLAS is found (another BLAS, another
OS) it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
from collections.abc import Iterator

log = logging.getLogger(__name__)

_SET = (
    "scipy_openblas_set_num_threads64_",
    "scipy_openblas_set_num_threads",
    "openblas_set_num_threads64_",
    "openblas_set_num_threads",
)
_GET = (
    "scipy_openblas_get_num_threads64_",
    "scipy_openblas_get_num_threads",
    "openblas_get_num_threads64_",
    "openblas_get_num_threads",
)
_api: tuple | None = None
_looked = False


def _find() -> tuple | None:
    global _api, _looked
    if _looked:
        return _api
    _looked = True
    import numpy  # noqa: F401  (make sure numpy's BLAS is loaded)

    try:
        with open("/proc/self/maps") as f:
            paths = sorted(
                {line.split()[-1] for line in f if "openblas" in line.lower() and ".so" in line}
            )
    except OSError:
        return None
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter = next((getattr(lib, n) for n in _SET if hasattr(lib, n)), None)
        getter = next((getattr(lib, n) for n in _GET if hasattr(lib, n)), None)
        if setter is not None and getter is not None:
            setter.argtypes = [ctypes.c_int]
            getter.restype = ctypes.c_int
            _api = (getter, setter)
            break
    if _api is None:
        log.debug("no OpenBLAS thread control found; BLAS threads left as they are")
    return _api


@contextlib.contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Run the body with at most ``n`` BLAS threads (best effort), then restore the previous
    count."""
    api = _find()
    if api is None:
        yield
        return
    getter, setter = api
    old = int(getter())
    if old == n:
        yield
        return
    setter(n)
    try:
        yield
    finally:
        setter(old)
