"""Motion: minimum-jerk profiles, per-finger timing windows, plans of holds and transitions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.errors import GloveValueError
from glove.io.recording import NO_LABEL, Phase
from glove.sim.motion import (
    FINGER_GROUPS,
    GROUP_OF_CHANNEL,
    MotionBuilder,
    finger_windows,
    min_jerk,
)


def test_min_jerk_starts_and_ends_at_rest():
    assert min_jerk(np.array(0.0)) == 0.0 and min_jerk(np.array(1.0)) == 1.0
    assert min_jerk(np.array(0.5)) == pytest.approx(0.5)
    h = 1e-4
    for tau in (h, 1 - h):  # velocity and acceleration vanish at both ends (finite differences)
        v = (min_jerk(np.array(tau + h)) - min_jerk(np.array(tau - h))) / (2 * h)
        a = (
            min_jerk(np.array(tau + h)) - 2 * min_jerk(np.array(tau)) + min_jerk(np.array(tau - h))
        ) / h**2
        assert abs(v) < 1e-5 and abs(a) < 1e-2
    tau = np.linspace(-0.5, 1.5, 401)
    s = min_jerk(tau)
    assert np.all(np.diff(s) >= 0) and s.min() == 0.0 and s.max() == 1.0  # clipped outside [0, 1]


def test_finger_groups_cover_every_channel_once():
    chans = sorted(c for _, group in FINGER_GROUPS for c in group)
    assert chans == list(range(22))


@settings(max_examples=200, deadline=None)
@given(
    lag=st.lists(st.floats(-0.5, 0.5), min_size=6, max_size=6),
    spread=st.floats(0.0, 0.9),
    seed=st.integers(0, 2**32 - 1),
)
def test_finger_windows_span_the_transition_and_keep_fingers_together(lag, spread, seed):
    on, off = finger_windows(np.array(lag), spread, np.random.default_rng(seed))
    assert np.all(on >= 0) and np.all(off <= 1 + 1e-12) and np.all(off > on)
    assert on.min() == pytest.approx(0.0, abs=1e-12) and off.max() == pytest.approx(1.0, abs=1e-12)
    for g in range(len(FINGER_GROUPS)):
        chans = GROUP_OF_CHANNEL == g
        assert np.ptp(on[chans]) == 0 and np.ptp(off[chans]) == 0


def test_a_lagging_finger_starts_later():
    lag = np.array([0.4, 0, 0, 0, 0, 0])  # the thumb lags
    on, _ = finger_windows(lag, 0.3, np.random.default_rng(1))
    assert on[0] > on[4:].max()


def test_plan_holds_then_moves_each_channel_in_its_own_window():
    a, b = np.zeros(22), np.full(22, 60.0)
    on = np.where(np.arange(22) < 11, 0.0, 0.5)
    off = np.where(np.arange(22) < 11, 0.5, 1.0)
    m = MotionBuilder(a)
    m.hold(a, 1.0, Phase.HOLD, label=3, button=True)
    m.move_to(b, 1.0, on, off)
    m.hold(b + 2.0, 1.0, Phase.REST)
    plan = m.build()
    assert plan.duration_s == 3.0 and len(plan) == 3
    t = np.array([0.0, 0.99, 1.25, 1.5, 1.75, 2.0, 2.5, 2.999])
    x, seg = plan.evaluate(t)
    assert seg.tolist() == [0, 0, 1, 1, 1, 2, 2, 2]
    assert np.all(x[:2] == 0)
    assert (
        x[2, 0] == pytest.approx(30.0) and x[2, 20] == 0.0
    )  # early channels half way, late not yet
    assert x[3, 0] == 60.0 and x[3, 20] == 0.0
    assert x[4, 20] == pytest.approx(30.0)
    assert np.allclose(x[6], 61.0)  # the hold sways to its end posture
    assert plan.label.tolist() == [3, NO_LABEL, NO_LABEL]
    assert plan.phase.tolist() == [Phase.HOLD, Phase.TRANSITION, Phase.REST]
    assert plan.button.tolist() == [True, False, False]


def test_plan_is_continuous_across_segment_boundaries():
    rng = np.random.default_rng(0)
    m = MotionBuilder(rng.uniform(0, 50, 22))
    for _ in range(5):
        m.hold(m._current + rng.normal(0, 0.5, 22), 0.7, Phase.HOLD)
        on, off = finger_windows(np.zeros(6), 0.4, rng)
        m.move_to(rng.uniform(0, 50, 22), 0.5, on, off)
    plan = m.build()
    t = np.arange(0, plan.duration_s, 0.001)
    x, _ = plan.evaluate(t)
    assert np.abs(np.diff(x, axis=0)).max() < 0.5  # no jumps at 1 ms resolution


def test_builder_errors_name_the_problem():
    m = MotionBuilder(np.zeros(22))
    with pytest.raises(GloveValueError, match="motion plan is empty"):
        m.build()
    with pytest.raises(GloveValueError, match=r"motion segment 0: duration must be > 0 s, got 0.0"):
        m.hold(np.zeros(22), 0.0, Phase.HOLD)
    with pytest.raises(GloveValueError, match="tau_on/tau_off must be 22 fractions"):
        m.move_to(np.zeros(22), 1.0, np.full(22, 0.5), np.full(22, 0.5))
    with pytest.raises(GloveValueError, match="expected 22 finite angles"):
        MotionBuilder(np.zeros(3))
