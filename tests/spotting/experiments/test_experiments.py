"""Tests of spotting/experiments/runner.py and spotting/experiments/paper_values.py: the protocol of Tests 1–4."""

from __future__ import annotations

import numpy as np
import pytest

from spotting.config import NonGestures, Trainer
from spotting.errors import SpottingError
from spotting.experiments import runner as experiments
from spotting.experiments.paper_values import PAPER_TESTS
from spotting.experiments.runner import TESTS, ExperimentSettings, run_experiments


def test_the_four_tests_follow_the_paper():
    assert [TESTS[i].n_lag for i in (1, 2, 3, 4)] == [1, 3, 3, 3]
    assert [TESTS[i].paper_nongestures for i in (1, 2, 3, 4)] == [
        NonGestures.NONE,
        NonGestures.NONE,
        NonGestures.MANUAL,
        NonGestures.NONE,
    ]
    assert len(experiments.gestures_of(TESTS[1].gesture_set)) == 10
    assert experiments.gestures_of(TESTS[4].gesture_set) == tuple(f"G{i}" for i in range(1, 31))
    with pytest.raises(SpottingError, match="unknown gesture set 'x'; expected 'paper' or 'test4'"):
        experiments.gestures_of("x")


def test_paper_values_hold_the_reported_means_and_no_invented_rows():
    assert {n: t.mean_rr_pct for n, t in PAPER_TESTS.items()} == {
        1: 98.4,
        2: 99.3,
        3: 99.8,
        4: 96.3,
    }
    d = PAPER_TESTS[1].to_dict(("G1", "G2"))
    assert d["mean_rr"] == 98.4 and d["per_gesture"] == {"G1": None, "G2": None}
    assert "Neto" in d["source"]


def test_paper_and_ours_configurations():
    cfg = experiments.spotter_config(TESTS[3], "paper", seed=5)
    assert (cfg.trainer, cfg.epochs, cfg.alpha, cfg.beta) == (Trainer.BACKPROP, 10_000, 0.1, 0.1)
    assert (
        cfg.nongestures is NonGestures.MANUAL and cfg.n_lag == 3 and cfg.min_active_k == 1 and cfg.seed == 5
    )
    assert experiments.spotter_config(TESTS[1], "paper").n_lag == 1
    ours = experiments.spotter_config(TESTS[1], "ours")
    assert (
        ours.trainer is Trainer.FAST
        and ours.min_active_k > 1
        and ours.nongestures & (NonGestures.MINED | NonGestures.RANDOM)
        and not ours.nongestures & NonGestures.MANUAL
    )
    assert ours.n_lag == 1
    with pytest.raises(
        SpottingError, match="unknown configuration 'mine'; expected one of paper, ours"
    ):
        experiments.spotter_config(TESTS[1], "mine")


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


def test_run_experiments_rejects_unknown_tests_and_configs():
    with pytest.raises(SpottingError, match=r"unknown test\(s\) \[5\]"):
        run_experiments([5])
    with pytest.raises(SpottingError, match=r"unknown configuration\(s\) \['x'\]"):
        run_experiments([1], configs=["x"])


def test_calibrated_sim_names_valid_fields_on_a_typo():
    with pytest.raises(SpottingError, match="unknown SimConfig field.*valid fields:"):
        experiments.calibrated_sim(not_a_field=1.0)


TINY = ExperimentSettings(reps=2, users=2, train_reps=3, seed=3)


def test_user_data_is_deterministic_and_shared_by_tests_1_to_3():
    a = experiments.make_user_data("paper", TINY)
    b = experiments.make_user_data("paper", TINY)
    assert len(a) == 2
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.train.angles, y.train.angles) and np.array_equal(
            x.test.angles, y.test.angles
        )
    assert not np.array_equal(a[0].test.angles[:50], a[1].test.angles[:50])  # two different users
    # The test stream is the paper's sequence: 10 gestures x reps holds, G8 first.
    m = experiments.stream_metrics(a[0].test, [None] * len(a[0].test))
    assert m.occurrences == 10 * TINY.reps and m.holds[0].gesture == "G8"
    assert a[0].train.meta.get("demonstration_time_s", 0) > 0


def test_a_tiny_run_scores_every_gesture_and_formats_both_tables():
    res = run_experiments([1], TINY, configs=["paper", "ours"])
    assert res[1].results["paper"].metrics.occurrences == 10 * TINY.reps * TINY.users
    r = res[1]
    assert set(r.results) == {"paper", "ours"}
    for c in ("paper", "ours"):
        m = r.results[c].metrics
        assert m.occurrences == 10 * TINY.reps * TINY.users
        assert set(m.per_gesture) == {f"G{i}" for i in range(1, 11)}
        assert r.results[c].computational_time_s > 0 and r.results[c].training_time_s > 0
        assert len(r.results[c].per_user) == TINY.users
    t2 = experiments.format_table_ii(res)
    t3 = experiments.format_table_iii(res)
    assert "Table II" in t2 and "10 gestures, n=1" in t2
    lines = t3.splitlines()
    assert any(line.startswith("G6 ") for line in lines) and any(
        line.startswith("mean") for line in lines
    )
    assert "98.4" in t3 and "–" in t3  # the reported mean, and unknown per-gesture values as dashes
    doc = experiments.results_to_json(res, TINY)
    assert doc["tests"]["1"]["paper"]["mean_rr"] == pytest.approx(
        r.results["paper"].metrics.mean_rr_pct
    )
    assert doc["settings"]["users"] == 2


def test_worker_processes_give_the_same_results_as_one_process():
    settings = ExperimentSettings(reps=1, users=2, train_reps=2, seed=4)
    serial = run_experiments([2], settings, configs=["ours"], jobs=1)[2].results["ours"]
    pooled = run_experiments([2], settings, configs=["ours"], jobs=2)[2].results["ours"]
    assert [h.outcome for h in serial.metrics.holds] == [h.outcome for h in pooled.metrics.holds]
    assert serial.metrics.to_dict()["per_gesture"] == pooled.metrics.to_dict()["per_gesture"]
    assert sorted(serial.per_user) == sorted(pooled.per_user)
    with pytest.raises(SpottingError, match="jobs must be a positive integer, got 0"):
        run_experiments([2], settings, jobs=0)


@pytest.mark.slow
def test_full_reproduction_of_tests_1_to_3_lands_within_1p5_points_and_g6_is_weak_in_test_1():
    settings = ExperimentSettings()  # the defaults of `glove-teleop reproduce`
    res = run_experiments([1, 2, 3], settings, configs=["paper"], jobs=2)
    for n, r in res.items():
        got = r.results["paper"].metrics.mean_rr_pct
        assert abs(got - PAPER_TESTS[n].mean_rr_pct) <= 1.5, (n, got)
    m1 = res[1].results["paper"].metrics
    per = m1.per_gesture
    weakest = sorted(per, key=lambda g: per[g].trial_rr_pct)[:3]
    assert "G6" in weakest, {g: per[g].trial_rr_pct for g in per}
    # ... because of what is reported on the way from G5 to G6 (the paper's Fig. 2 reason): that
    # transition
    # is among the three that cause the most insertions.
    assert "G5->G6" in list(m1.insertion_pairs())[:3], m1.insertion_pairs()
    # Test 3's manual non-gestures (picked in G5->G6 and G6->G7) remove most G5->G6 errors.
    m3 = res[3].results["paper"].metrics
    assert sum(m3.insertion_pairs().get("G5->G6", {}).values()) < sum(
        m1.insertion_pairs()["G5->G6"].values()
    )


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="known gap: the paper's net (batch backprop, 10 000 iterations) underfits "
    "30 classes; RR ~55 % against the paper's 96.3 % (README)",
)
def test_full_reproduction_of_test_4_lands_within_1p5_points():
    res = run_experiments([4], ExperimentSettings(), configs=["paper"], jobs=2)
    assert abs(res[4].results["paper"].metrics.mean_rr_pct - PAPER_TESTS[4].mean_rr_pct) <= 1.5
