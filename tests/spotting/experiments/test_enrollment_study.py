"""Tests of spotting/experiments/enrollment_study.py: the k curve on unseen simulated users."""

from __future__ import annotations

import pytest

from spotting.experiments import runner
from spotting.experiments.enrollment_study import (
    enrollment_curve,
    format_curve,
    population_config,
)
from spotting.training.population import simulate_population, train_population


def test_curve_scores_every_test_and_k_on_the_evaluation_users():
    gestures = runner.gestures_of("paper")
    sessions = simulate_population(
        gestures, n_users=2, demos=1, seed=3, sim=runner.calibrated_sim()
    )
    pop = train_population(sessions, population_config(3).replace(epochs=60), gestures)
    pts = enrollment_curve((2,), (0, 1), seeds=(1,), users=1, reps=2, population={3: pop})
    assert [(p.test, p.k) for p in pts] == [(2, 0), (2, 1)]
    assert all(p.metrics.occurrences == 20 for p in pts)
    assert list(pts[1].per_user_rr) == ["1/1"]
    table = format_curve(pts)
    assert table.splitlines()[0].startswith("| test | k |") and len(table.splitlines()) == 4


@pytest.mark.slow
def test_k1_enrollment_reaches_the_issue_targets_on_unseen_users():
    """Issue 12 section 3: k = 1, mean RR >= 99 % and <= 2 insertions per 1 000, Tests 1-2, unseen
    simulated users (seed 1, 3 users; the method was tuned on seed 0)."""
    pts = enrollment_curve((1, 2), (1,), seeds=(1,), users=3, reps=20)
    for p in pts:
        assert p.metrics.mean_rr_pct >= 99.0, (p.test, p.metrics.mean_rr_pct)
        assert p.metrics.insertions_per_1000 <= 2.0, (p.test, p.metrics.insertions_per_1000)
