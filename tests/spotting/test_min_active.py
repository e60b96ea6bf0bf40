"""Tests of spotting/min_active.py, including the hypothesis property of the issue."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spotting.errors import SpottingError
from spotting.min_active import MinActiveFilter

decisions = st.lists(st.sampled_from([None, "A", "B", "C"]), max_size=120)


@settings(max_examples=300, deadline=None)
@given(seq=decisions, k=st.integers(1, 8), m=st.integers(1, 8))
def test_never_reports_a_gesture_decided_for_fewer_than_k_consecutive_samples(seq, k, m):
    out = MinActiveFilter(k, m).run(seq)
    for t, g in enumerate(out):
        if g is not None and (t == 0 or out[t - 1] != g):  # a report of g starts at t
            assert t + 1 >= k and all(d == g for d in seq[t - k + 1 : t + 1])


@settings(max_examples=300, deadline=None)
@given(seq=decisions, k=st.integers(1, 8), m=st.integers(1, 8))
def test_reports_only_decided_gestures_and_releases_within_m(seq, k, m):
    out = MinActiveFilter(k, m).run(seq)
    for t, g in enumerate(out):
        if g is not None:
            assert g in seq[: t + 1]
            # a reported gesture was decided within the last m samples
            assert g in seq[max(0, t - m + 1) : t + 1]


@settings(max_examples=100, deadline=None)
@given(seq=decisions)
def test_k1_m1_is_the_identity(seq):
    assert MinActiveFilter(1, 1).run(seq) == seq


def test_worked_example_switch_release_and_reset():
    f = MinActiveFilter(k_on=3, m_off=2)
    seq = ["A", "A", "A", None, "A", "B", "B", "B", None, None, None]
    # A is released after m=2 samples without it, B is reported once decided k=3 times in a row
    assert f.run(seq) == [None, None, "A", "A", "A", "A", None, "B", "B", None, None]
    f.reset()
    assert f.update("A") is None


def test_bad_parameters_are_named():
    with pytest.raises(SpottingError, match="k_on must be an integer >= 1 \\(samples\\), got 0"):
        MinActiveFilter(0, 1)
    with pytest.raises(SpottingError, match="m_off must be an integer >= 1"):
        MinActiveFilter(1, 2.5)
