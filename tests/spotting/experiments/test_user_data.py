"""Tests of spotting/experiments/{settings,calibration,user_data}.py: what a reproduction
simulates."""

from __future__ import annotations

import numpy as np
import pytest

from spotting.errors import SpottingError
from spotting.evaluation.stream_metrics import stream_metrics
from spotting.experiments.calibration import calibrated_sim
from spotting.experiments.settings import ExperimentSettings
from spotting.experiments.user_data import make_user_data


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"reps": 0}, "reps must be a positive integer, got 0"),
        ({"users": True}, "users must be a positive integer, got True"),
        ({"seed": -1}, "seed must be a non-negative integer, got -1"),
    ],
)
def test_settings_are_validated(kwargs, message):
    with pytest.raises(SpottingError, match=message):
        ExperimentSettings(**kwargs)


def test_calibrated_sim_names_valid_fields_on_a_typo():
    with pytest.raises(SpottingError, match="unknown SimConfig field.*valid fields:"):
        calibrated_sim(not_a_field=1.0)


TINY = ExperimentSettings(reps=2, users=2, train_reps=3, seed=3)


def test_user_data_is_deterministic_and_shared_by_tests_1_to_3():
    a = make_user_data("paper", TINY)
    b = make_user_data("paper", TINY)
    assert len(a) == 2
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.train.angles, y.train.angles) and np.array_equal(
            x.test.angles, y.test.angles
        )
    assert not np.array_equal(a[0].test.angles[:50], a[1].test.angles[:50])  # two different users
    # The test stream is the paper's sequence: 10 gestures x reps holds, G8 first.
    m = stream_metrics(a[0].test, [None] * len(a[0].test))
    assert m.occurrences == 10 * TINY.reps and m.holds[0].gesture == "G8"
    assert a[0].train.meta.get("demonstration_time_s", 0) > 0
