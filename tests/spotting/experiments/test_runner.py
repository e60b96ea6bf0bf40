"""Tests of spotting/experiments/runner.py and tables.py: the jobs, the worker pool, the tables."""

from __future__ import annotations

import json

import pytest

from spotting.errors import SpottingError
from spotting.experiments.paper_values import PAPER_TESTS
from spotting.experiments.runner import run_experiments
from spotting.experiments.settings import ExperimentSettings
from spotting.experiments.tables import format_table_ii, format_table_iii, results_to_json

TINY = ExperimentSettings(reps=2, users=2, train_reps=3, seed=3)


def test_run_experiments_rejects_unknown_tests_and_configs():
    with pytest.raises(SpottingError, match=r"unknown test\(s\) \[5\]"):
        run_experiments([5])
    with pytest.raises(SpottingError, match=r"unknown configuration\(s\) \['x'\]"):
        run_experiments([1], configs=["x"])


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
    t2 = format_table_ii(res)
    t3 = format_table_iii(res)
    assert "Table II" in t2 and "10 gestures, n=1" in t2
    lines = t3.splitlines()
    assert any(line.startswith("G6 ") for line in lines) and any(
        line.startswith("mean") for line in lines
    )
    assert "98.4" in t3 and "–" in t3  # the reported mean, and unknown per-gesture values as dashes
    doc = results_to_json(res, TINY)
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
def test_full_reproduction_of_test_4_with_the_papers_online_backprop_lands_within_1p5_points():
    res = run_experiments([4], ExperimentSettings(), configs=["paper"], jobs=2)
    r = res[4].results["paper"]
    assert r.spotter_config.backprop_mode == "online"
    assert abs(r.metrics.mean_rr_pct - PAPER_TESTS[4].mean_rr_pct) <= 1.5
    # the 84 s budget for one net of Test 4 is a speed target: the bench's, never a test's


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="known gap of the other reading: one mean-gradient update per epoch (10 000 epochs, "
    "alpha 0.1) underfits 30 classes; RR ~55 % against the paper's 96.3 % (docs/spotting.md)",
)
def test_full_reproduction_of_test_4_with_batch_backprop_lands_within_1p5_points():
    res = run_experiments([4], ExperimentSettings(), configs=["paper_batch"], jobs=2)
    assert (
        abs(res[4].results["paper_batch"].metrics.mean_rr_pct - PAPER_TESTS[4].mean_rr_pct) <= 1.5
    )


UNSEEN = ExperimentSettings(users=3, seed=1)
"""``ours`` was tuned on seed 0: the issue's targets are checked on seed 1, 3 users."""

TEN_GESTURES_GAP = (
    "known gap: ours reaches 99.93 / 99.90 % on Tests 1-2 but 99.80 % on Test 3 (5 deletions and "
    "1 substitution in 3 000 holds; Test 3's ours is Test 2's with another training seed), "
    "short of 99.9 % (seed 1, 3 users; docs/spotting.md)"
)
THIRTY_GESTURES_GAP = (
    "known gap: ours reaches 99.20 % on Test 4 (56 substitutions, 16 deletions in 9 000 holds: net "
    "1 confuses similar gestures while they are held), short of 99.5 % (seed 1, 3 users)"
)


@pytest.fixture(scope="module")
def ours_unseen():
    return run_experiments([1, 2, 3, 4], UNSEEN, configs=["ours"], jobs=2)


@pytest.mark.slow
def test_ours_makes_at_most_one_false_command_per_1000_gestures_on_unseen_users(ours_unseen):
    for n, r in ours_unseen.items():
        m = r.results["ours"].metrics
        assert m.insertions_per_1000 <= 1.0, (n, m.insertions_per_1000)
        assert m.false_commands_per_hour <= 2.5, (n, m.false_commands_per_hour)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=TEN_GESTURES_GAP)
def test_ours_recognises_at_least_99p9_percent_of_ten_gestures_on_unseen_users(ours_unseen):
    for n in (1, 2, 3):
        assert ours_unseen[n].results["ours"].metrics.mean_rr_pct >= 99.9, n


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=THIRTY_GESTURES_GAP)
def test_ours_recognises_at_least_99p5_percent_of_thirty_gestures_on_unseen_users(ours_unseen):
    assert ours_unseen[4].results["ours"].metrics.mean_rr_pct >= 99.5


def test_paper_is_its_reading_run_once_and_both_readings_are_in_the_json():
    from spotting.experiments.paper_tests import PAPER_READING
    from spotting.experiments.tables import format_test4_time

    settings = ExperimentSettings(
        reps=1,
        users=1,
        train_reps=2,
        seed=3,
        spotter_overrides=(("paper_online", "epochs", 20), ("paper_batch", "epochs", 20)),
    )
    seen: list[str] = []
    res = run_experiments(
        [4], settings, configs=["paper", "paper_online", "paper_batch"], progress=seen.append
    )
    assert len(seen) == 2  # paper and its reading are one job
    r = res[4].results
    assert json.dumps(r["paper"].metrics.to_dict()) == json.dumps(
        r[PAPER_READING].metrics.to_dict()
    )  # as JSON: NaN latencies compare equal
    assert r["paper_online"].spotter_config.backprop_mode == "online"
    assert r["paper_batch"].spotter_config.backprop_mode == "batch"
    doc = results_to_json(res, settings)["tests"]["4"]
    assert set(doc["paper"]) == set(doc["paper_online"]) == set(doc["paper_batch"])
    assert "false_commands_per_hour" in doc["paper_batch"] and "p95" in doc["paper"]["latency_ms"]
    assert (
        "paper " not in format_table_ii(res).splitlines()[1] + " "
    )  # printed once, as its reading
    line = format_test4_time(res)
    assert "the paper: 140 min" in line and "paper_batch" in line
    only = run_experiments([4], settings, configs=["paper_batch"])
    assert set(only[4].results) == {"paper_batch"}
