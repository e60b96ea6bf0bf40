"""Tests of spotting/stillness.py and the gate in the spotter: still hands pass, moving ones do not,
one sample at a time exactly as for a whole stream."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.io.recording import Phase
from glove.sample import GloveSample
from spotting.config import SpotterConfig
from spotting.errors import SpottingError, TrainingDataError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.spot import Stage
from spotting.spotter import Spotter
from spotting.stillness import StillnessGate, fit_max_speed, speeds_deg_s, still_mask


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(0, 60),
    window=st.integers(1, 6),
    v=st.floats(1.0, 400.0),
    seed=st.integers(0, 2**16),
)
def test_the_gate_one_sample_at_a_time_equals_the_whole_stream_mask(n, window, v, seed):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 0.02, n))
    a = np.cumsum(rng.normal(0, rng.uniform(0.01, 3.0), (n, 22)), axis=0)
    gate = StillnessGate(window, v)
    online = np.array([gate.update(float(t[i]), a[i]) for i in range(n)], dtype=bool)
    np.testing.assert_array_equal(online, still_mask(t, a, window, v))
    gate.reset()
    assert [gate.update(float(t[i]), a[i]) for i in range(min(n, window))] == [False] * min(
        n, window
    )


def test_the_speed_is_the_displacement_over_the_window_per_second():
    t = np.arange(5) * 0.015
    a = np.zeros((5, 22))
    a[:, 0] = np.arange(5) * 1.5  # 100 deg/s on one joint
    s = speeds_deg_s(t, a, 2)
    assert np.isnan(s[:2]).all() and s[2:] == pytest.approx(100.0)
    assert still_mask(t, a, 2, 101.0)[2:].all() and not still_mask(t, a, 2, 99.0).any()
    assert fit_max_speed(np.array([1.0] * 19 + [np.nan]), 1.5) == pytest.approx(1.5)
    with pytest.raises(TrainingDataError, match="no hold samples"):
        fit_max_speed(np.array([np.nan]), 1.5)
    with pytest.raises(SpottingError, match="window must be an integer >= 1, got 0"):
        StillnessGate(0, 1.0)
    with pytest.raises(SpottingError, match="max_speed_deg_s must be finite and > 0"):
        StillnessGate(2, 0.0)


def test_the_spotter_drops_an_accepted_gesture_while_the_hand_moves(tmp_path):
    net = MLP(1, None)
    net.b2[:] = 5.0  # always accepts G1
    cfg = SpotterConfig(n_lag=1, stillness_window=2, stillness_deg_s=50.0)
    spotter = Spotter(net, ["G1"], Scaler.identity(), cfg)
    angles = [0.0, 0.0, 0.0, 0.0, 3.0, 6.0, 6.0, 6.0, 6.0]  # still, a 200 deg/s move, still
    spots = [spotter.push(GloveSample(i * 0.015, np.full(22, a))) for i, a in enumerate(angles)]
    assert [s.gesture for s in spots] == [None, None, "G1", "G1", None, None, None, "G1", "G1"]
    assert [s.rejected_by for s in spots[4:7]] == [Stage.MOTION] * 3
    assert all(s.candidate == "G1" for s in spots[1:])
    back = Spotter.load(spotter.save(tmp_path / "gate"))
    assert back.config.stillness_deg_s == 50.0
    again = [back.push(GloveSample(i * 0.015, np.full(22, a))) for i, a in enumerate(angles)]
    assert again == spots
    with pytest.raises(SpottingError, match="stillness_deg_s is 0"):
        Spotter(net, ["G1"], Scaler.identity(), SpotterConfig(stillness_window=2))


def test_training_fits_the_threshold_on_the_holds():
    from spotting.training.pipeline import train_spotter
    from tests.support import synth

    lib = synth.shapes(3)
    rec = synth.demonstrations(["G1", "G2", "G3"], lib, reps=3)
    cfg = SpotterConfig.ours(epochs=30, random_shapes=100, stillness_window=3)
    spotter, summary = train_spotter([rec], cfg)
    v = spotter.config.stillness_deg_s
    assert v > 0 and any("stillness gate" in n for n in summary.notes)
    held = np.asarray(rec.phase) == Phase.HOLD
    s = speeds_deg_s(rec.t, rec.angles, 3)
    assert np.nanmedian(s[held]) < v < np.nanmax(s)
