"""Tests of spotting/training/nongestures.py and spotting/training/kmeans.py."""

from __future__ import annotations

import numpy as np
import pytest

from glove.io.recording import META_NONGESTURE_CLASSES
from spotting.errors import SpottingError, TrainingDataError
from spotting.features import Scaler
from spotting.training.kmeans import kmeans
from spotting.training.nongestures import (
    manual_nongestures,
    mined_nongestures,
    named_nongesture_classes,
    random_nongestures,
)
from spotting.training.training_set import build_training_set
from tests.support import synth as _synth


@pytest.fixture(scope="module")
def lib():
    return _synth.shapes(7)


def test_manual_picks_the_papers_transition_samples(lib):
    rec = _synth.stream(["G5", "G6", "G7", "G5", "G6", "G7"], lib, transition=30, noise_deg=0.0)
    ts = build_training_set([rec], 3)
    ng = manual_nongestures(ts)
    assert ng.class_names == ("NG1", "NG2", "NG3")
    assert np.bincount(ng.labels).tolist() == [2, 2, 1 + 1]  # two G5->G6, two G6->G7 transitions
    # NG1 lies a third of the way from G5 to G6 (x(t) part of the features)
    expected = lib["G5"] + 10 / 30 * (lib["G6"] - lib["G5"])
    np.testing.assert_allclose(ng.features[ng.labels == 0][0, :22], expected, atol=1e-9)


def test_manual_synthesises_a_pick_when_the_transition_never_occurs(lib):
    rec = _synth.demonstrations(["G5", "G7", "G6"], lib, reps=2, seed=3)
    ts = build_training_set([rec], 3)
    ng = manual_nongestures(ts, picks=(("G7", "G5", (0.5,)),), synthesised=7)
    assert len(ng) == 7 and "synthesised" in ng.notes[0]
    np.testing.assert_allclose(ng.features[:, :22].mean(0), 0.5 * (lib["G5"] + lib["G7"]), atol=3.0)
    with pytest.raises(
        TrainingDataError, match="no hold of G9 in the training data \\(classes held: G5, G6, G7\\)"
    ):
        manual_nongestures(ts, picks=(("G9", "G5", (0.5,)),))
    with pytest.raises(TrainingDataError, match="fraction must be in \\[0, 1\\], got 1.5"):
        manual_nongestures(ts, picks=(("G5", "G6", (1.5,)),))


def test_mined_clusters_only_the_false_accepts_into_at_most_k_classes():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(c, 0.1, (30, 44)) for c in (-3.0, 0.0, 3.0)])
    accepted = np.zeros(90, bool)
    accepted[:60] = True
    ng = mined_nongestures(x, accepted, Scaler.identity(), 5, np.random.default_rng(1))
    assert len(ng) == 60 and len(ng.class_names) <= 5 and ng.class_names[0] == "MINED1"
    assert not np.any(np.isin(ng.features[:, 0].round(), [3.0]))
    two = mined_nongestures(x, accepted, Scaler.identity(), 2, np.random.default_rng(1))
    assert len(two.class_names) == 2 and sorted(np.bincount(two.labels).tolist()) == [30, 30]
    none = mined_nongestures(x, np.zeros(90, bool), Scaler.identity(), 5, np.random.default_rng(1))
    assert len(none) == 0 and "accepted none of 90" in none.notes[0]


def test_random_shapes_keep_away_from_every_gesture(lib):
    rec = _synth.demonstrations(["G1", "G2", "G3"], lib, reps=3, seed=4)
    ts = build_training_set([rec], 3)
    scaler = Scaler.fit(ts.features)
    ng = random_nongestures(
        ts, ["G1", "G2", "G3"], scaler, 600, 6, np.random.default_rng(2), margin=2.0
    )
    assert 0 < len(ng) <= 600 and len(ng.class_names) <= 6
    for g in ("G1", "G2", "G3"):
        z = scaler.transform(ts.features[np.concatenate([r.rows for r in ts.hold_runs(g)])])
        c = z.mean(0)
        r95 = np.percentile(np.linalg.norm(z - c, axis=1), 95)
        assert np.all(np.linalg.norm(scaler.transform(ng.features) - c, axis=1) > 2.0 * r95)


def test_kmeans_recovers_separated_clusters_and_validates():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(c, 0.05, (n, 2)) for c, n in ((0, 40), (5, 25), (-5, 10))])
    centers, labels = kmeans(x, 3, np.random.default_rng(3))
    assert np.bincount(labels).tolist() == [40, 25, 10]  # ordered by size
    np.testing.assert_allclose(np.sort(centers[:, 0]), [-5, 0, 5], atol=0.05)
    c1, l1 = kmeans(np.ones((4, 2)), 3, np.random.default_rng(0))
    assert c1.shape == (1, 2) and np.all(l1 == 0)
    with pytest.raises(SpottingError, match="kmeans: k must be a positive integer, got 0"):
        kmeans(x, 0, np.random.default_rng(0))


def test_named_nongesture_classes_reads_the_key_and_its_older_spelling():
    assert META_NONGESTURE_CLASSES == "nongesture_classes"
    assert named_nongesture_classes({}) == ()
    assert named_nongesture_classes({"nongesture_classes": ["G7", "G8"]}) == ("G7", "G8")
    # glove.datasets.uc2017 wrote "non_gesture_classes" before the key had one constant
    both = {"nongesture_classes": ["G7"], "non_gesture_classes": ["G7", "23"]}
    assert named_nongesture_classes(both) == ("G7", "23")
    with pytest.raises(TrainingDataError, match="meta\\['nongesture_classes'\\] must be a list"):
        named_nongesture_classes({"nongesture_classes": "G7"})
