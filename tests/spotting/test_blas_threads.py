"""``blas_threads`` limits numpy's BLAS for its body and restores the count after it."""

import numpy  # noqa: F401  (loads the BLAS that threadpoolctl looks for)
from threadpoolctl import threadpool_info

from spotting.blas_threads import blas_threads


def _blas_threads() -> list[int]:
    return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]


def test_the_body_runs_on_one_blas_thread_and_the_count_comes_back():
    before = _blas_threads()
    assert before, "numpy's BLAS was not found"
    with blas_threads(1):
        assert _blas_threads() == [1] * len(before)
    assert _blas_threads() == before


def test_the_count_comes_back_when_the_body_raises():
    before = _blas_threads()
    try:
        with blas_threads(1):
            raise KeyError("x")
    except KeyError:
        pass
    assert _blas_threads() == before
