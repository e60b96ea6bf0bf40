"""Tests of spotting/experiments/uc2017_enrolled.py: LOUO with k labelled snapshots of the test
user."""

from __future__ import annotations

import numpy as np
import pytest

from glove.datasets.uc2017 import default_path, load_uc2017
from spotting.experiments.uc2017_enrolled import enrollment_rows, evaluate_louo_enrolled
from spotting.experiments.uc2017_louo import LouoSettings
from tests.support import uc2017_synth as _uc2017_synth


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = tmp_path_factory.mktemp("uc") / "sg24.csv"
    return load_uc2017(_uc2017_synth.write_csv(path, per_class=4))


def test_enrollment_rows_take_k_per_class_and_refuse_too_few():
    gesture = np.repeat(np.arange(1, 4), 3)
    rows = np.arange(9)
    picks = enrollment_rows(gesture, rows, 2, np.random.default_rng(0))
    assert picks is not None and np.bincount(gesture[picks]).tolist() == [0, 2, 2, 2]
    assert enrollment_rows(gesture, rows, 3, np.random.default_rng(0)) is None


SETTINGS = LouoSettings(ours_epochs=40, ensemble=1)


@pytest.fixture(scope="module")
def serial(synthetic):
    return evaluate_louo_enrolled(synthetic, (1, 3, 4), SETTINGS)


def test_enrolled_louo_scores_only_the_snapshots_not_used_for_enrollment(serial):
    res = serial
    assert sorted(res["enrolled"]) == ["1", "3", "4"]
    assert set(res["enrolled"]["1"]["per_user"]) == {"1", "2", "3"}
    assert 0 <= res["enrolled"]["1"]["accuracy"] <= 100
    assert res["details"]["skipped_users"] == {"4": [1, 2, 3]}  # 4 per class: none left to score
    assert res["enrolled"]["4"] == {"accuracy": None, "per_user": {}}
    assert "ours adapted" in res["details"]["method"]


def test_worker_processes_give_the_serial_figures_bit_for_bit(synthetic, serial):
    """One job per (k, held-out user), seeded by (seed, user, k); progress once per job, the
    skipped (k = 4) ones included."""
    notes: list[str] = []
    pooled = evaluate_louo_enrolled(synthetic, (1, 3, 4), SETTINGS, jobs=2, progress=notes.append)
    assert pooled["enrolled"] == serial["enrolled"]
    untimed = {k: v for k, v in serial["details"].items() if k != "seconds"}
    assert {k: v for k, v in pooled["details"].items() if k != "seconds"} == untimed
    assert pooled["details"]["seconds"] > 0
    assert len(notes) == 3 * 3 and sum(n.endswith("skipped") for n in notes) == 3


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 12 target 98 % at k = 1 not reached: measured 92.5 % (ours without enrollment "
    "91.9 %); user 1 stays at 88 %, weighting the snapshots 4x or 16x gives 93.2 / 93.0 %",
)
def test_real_uc2017_k1_enrollment_reaches_98_percent():
    """Issue 12 section 3: UC2017 LOUO with 1 labelled snapshot per class of the test user."""
    res = evaluate_louo_enrolled(load_uc2017(default_path()), (1,))
    assert res["enrolled"]["1"]["accuracy"] >= 98.0
