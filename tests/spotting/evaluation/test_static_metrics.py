"""Tests of spotting/evaluation/static_metrics.py: snapshot accuracy, confusion, open-set rates."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spotting.errors import TrainingDataError
from spotting.evaluation.static_metrics import static_metrics


def test_static_accuracy_confusion_and_rejected_column():
    yt = ["a", "a", "b", "b", "c"]
    yp = ["a", "b", "b", None, "c"]
    s = static_metrics(yt, yp)
    assert s.classes == ("a", "b", "c")
    assert s.accuracy_pct == pytest.approx(60.0)
    assert s.confusion.tolist() == [[1, 1, 0, 0], [0, 1, 0, 1], [0, 0, 1, 0]]
    assert s.per_class_pct == {"a": 50.0, "b": 50.0, "c": 100.0}
    assert s.rejected_pct == pytest.approx(20.0)


def test_static_open_set_false_accept_and_recognised():
    # Classes 1-2 gestures, 3-4 non-gestures (numbers compare as strings).
    yt = [1, 1, 2, 2, 3, 3, 4, 4]
    yp = [1, None, 2, 1, None, 3, 1, None]
    s = static_metrics(yt, yp, nongesture_classes=[3, 4])
    assert s.recognised_pct == pytest.approx(50.0)  # 2 of the 4 gesture samples exactly right
    assert s.false_accept_pct == pytest.approx(
        25.0
    )  # one of 4 non-gesture samples accepted as gesture 1
    assert s.classes == ("1", "2", "3", "4")


def test_static_natural_order_and_errors():
    s = static_metrics(["G10", "G2"], ["G10", "G2"])
    assert s.classes == ("G2", "G10") and s.accuracy_pct == 100.0
    with pytest.raises(TrainingDataError, match="y_true has 2 entries but y_pred has 1"):
        static_metrics(["a", "b"], ["a"])
    with pytest.raises(TrainingDataError, match="no samples"):
        static_metrics([], [])
    with pytest.raises(TrainingDataError, match=r"class\(es\) z not in classes \(a, b\)"):
        static_metrics(["a", "z"], ["a", "b"], classes=["a", "b"])


@settings(max_examples=80, deadline=None)
@given(data=st.data(), n=st.integers(1, 60))
def test_property_static_confusion_counts_every_sample_and_accuracy_is_its_trace(data, n):
    labels = ["a", "b", "c", "d"]
    yt = data.draw(st.lists(st.sampled_from(labels), min_size=n, max_size=n))
    yp = data.draw(st.lists(st.sampled_from(labels + [None]), min_size=n, max_size=n))
    s = static_metrics(yt, yp, classes=labels, nongesture_classes=["d"])
    assert s.confusion.sum() == n
    assert s.accuracy_pct == pytest.approx(100.0 * np.trace(s.confusion[:, :4]) / n)
    perm = data.draw(st.permutations(range(n)))
    s2 = static_metrics(
        [yt[i] for i in perm], [yp[i] for i in perm], classes=labels, nongesture_classes=["d"]
    )
    assert np.array_equal(s.confusion, s2.confusion)
    for v in (s.recognised_pct, s.false_accept_pct, s.rejected_pct):
        assert np.isnan(v) or 0.0 <= v <= 100.0
