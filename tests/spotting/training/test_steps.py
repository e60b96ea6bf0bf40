"""Tests of spotting/training/steps.py: each step of train_spotter on its own."""

from __future__ import annotations

import numpy as np
import pytest

from spotting.config import NonGestures, SpotterConfig
from spotting.errors import TrainingDataError
from spotting.features import Scaler
from spotting.training.steps import (
    gesture_classes,
    gesture_patterns,
    named_nongestures,
    nongestures_before_net1,
    one_hot,
    train_net,
)
from spotting.training.training_set import build_training_set
from tests.support import synth as _synth

G = ["G1", "G2", "G3", "G4"]


@pytest.fixture(scope="module")
def ts():
    return build_training_set([_synth.demonstrations(G, _synth.shapes(5), reps=3, seed=4)], 3)


def test_gesture_classes_leave_out_named_nongestures_and_check_the_asked_ones(ts):
    classes, named = gesture_classes(ts, {"G4"}, None, n_recordings=1)
    assert classes == ("G1", "G2", "G3") and named == ["G4"]
    assert gesture_classes(ts, set(), ["G2", "G1"], n_recordings=1)[0] == ("G2", "G1")
    with pytest.raises(TrainingDataError, match=r"gesture class\(es\) G9 have no hold samples"):
        gesture_classes(ts, set(), ["G1", "G9"], n_recordings=1)
    with pytest.raises(TrainingDataError, match=r"no gesture holds .*recordings: 1"):
        gesture_classes(ts, set(G), None, n_recordings=1)


def test_gesture_patterns_take_the_configured_counts_per_hold_and_per_movement(ts):
    classes = tuple(G)
    pats = gesture_patterns(ts, classes, SpotterConfig(patterns_per_hold=2))
    assert pats.x_pos.shape == (2 * 3 * len(G), ts.features.shape[1])
    assert np.bincount(pats.y_pos).tolist() == [6, 6, 6, 6]
    assert pats.neg_rows.size == pats.neg_group.size > 0
    movement = np.concatenate([r.rows for r in ts.movement_runs()])
    assert np.isin(pats.neg_rows, movement).all()  # negatives only from movements
    none = gesture_patterns(ts, classes, SpotterConfig(negatives_per_transition=0))
    assert none.neg_rows.size == 0 and none.neg_group.size == 0


def test_nongestures_before_net1_follow_the_mode(ts):
    classes = ("G1", "G2", "G3")
    cfg = SpotterConfig(random_shapes=100, max_nongesture_classes=3)
    pats = gesture_patterns(ts, classes, cfg)
    named = named_nongestures(ts, ["G4"], cfg)
    assert named.class_names == ("G4",) and len(named) == 3
    scaler = Scaler.fit(pats.x_pos)

    def run(mode):
        return nongestures_before_net1(
            ts,
            pats,
            named,
            scaler,
            cfg.replace(nongestures=mode),
            (),
            np.random.default_rng(0),
            np.random.default_rng(1),
        )

    assert len(run(NonGestures.NONE)) == 0  # without net 2 the named ones are net 1's negatives
    assert run(NonGestures.MINED).class_names == ("G4",)  # mined ones come after net 1
    rand = run(NonGestures.RANDOM).class_names
    assert rand[0] == "G4" and 1 < len(rand) <= 4 and rand[1].startswith("RAND")


def test_train_net_fits_one_hot_targets_and_all_zero_negatives():
    assert one_hot(np.array([1, -1, 0]), 2).tolist() == [[0, 1], [0, 0], [1, 0]]
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(-2, 0.1, (20, 4)), rng.normal(2, 0.1, (20, 4))])
    labels = np.repeat([0, -1], 20)
    cfg = SpotterConfig(trainer="fast", epochs=200, hidden=4)
    seen = []
    net, report = train_net(
        "net1", x, labels, 1, cfg, np.random.default_rng(1), lambda *a: seen.append(a)
    )
    y = net.forward(x)[:, 0]
    assert y[:20].min() > 0.5 > y[20:].max()
    assert report.trainer == "irprop+" and report.epochs == 200
    assert seen and seen[-1][:3] == ("net1", 200, 200)
