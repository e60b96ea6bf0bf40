"""``GloveRateGuard`` on made-up clocks: a glove faster than its period is refused, latency not."""

from __future__ import annotations

import numpy as np
import pytest

from teleop.session.rate_guard import FAST_GLOVE_SLACK_S, GloveRateGuard

PERIOD_S = 0.015


def _first_refusal(arrivals_s, period_s=PERIOD_S):
    """The index of the first sample refused, else None; sample k is stamped k * period_s."""
    guard = GloveRateGuard()
    for k, wall in enumerate(arrivals_s):
        if guard.check(k * period_s, float(wall)) is not None:
            return k
    return None


def test_a_glove_twice_as_fast_is_refused_early_in_the_second_window():
    k = _first_refusal([k * PERIOD_S / 2 for k in range(1000)])
    assert k is not None and 2.0 < k * PERIOD_S <= 2.0 + 2 * FAST_GLOVE_SLACK_S + PERIOD_S


@pytest.mark.parametrize("speed", [1.0, 1.05, 1.1])
def test_a_glove_at_or_near_its_period_runs_on(speed):
    assert _first_refusal([k * PERIOD_S / speed for k in range(4000)]) is None  # 60 s


@pytest.mark.parametrize("speed", [1.2, 1.5, 3.0])
def test_a_glove_well_beyond_its_period_is_refused(speed):
    assert _first_refusal([k * PERIOD_S / speed for k in range(4000)]) is not None


def test_random_latency_and_stalls_never_refuse_a_glove_at_its_period():
    rng = np.random.default_rng(7)
    for _ in range(50):
        n = 2000
        wall = np.arange(n) * PERIOD_S + rng.exponential(0.01, n)
        for start in rng.integers(0, n, 3):  # stalls of up to 1.5 s, then the backlog at once
            end = min(n, start + int(rng.uniform(0.1, 1.5) / PERIOD_S))
            wall[start:end] = wall[end - 1]
        wall = np.maximum.accumulate(wall)  # a queue: nothing overtakes
        assert _first_refusal(wall) is None


def test_a_silence_the_session_resynchronised_over_starts_the_comparison_again():
    guard = GloveRateGuard()
    for k in range(100):  # 1.5 s on time
        assert guard.check(k * PERIOD_S, 10.0 + k * PERIOD_S) is None
    # 5 s later on the wall clock; the session resynchronised the sample clock to the loop's
    for k in range(300):
        assert guard.check(7.0 + k * PERIOD_S, 15.0 + 1.5 + k * PERIOD_S) is None


def test_the_refusal_says_how_much_faster():
    guard = GloveRateGuard()
    why = None
    for k in range(1000):
        why = why or guard.check(k * PERIOD_S, k * PERIOD_S / 3)
    assert why is not None and "faster than its period" in why and "3.00x" in why


def test_settings_are_checked():
    with pytest.raises(ValueError, match="window_s, slack_s > 0"):
        GloveRateGuard(window_s=0.0)
