"""Tests of spotting/training/pipeline.py, steps.py and training_set.py: patterns from labelled
recordings, both nets."""

from __future__ import annotations

import numpy as np
import pytest

from glove.io.recording import Phase
from spotting.config import SpotterConfig
from spotting.errors import TrainingDataError
from spotting.training.pipeline import train_spotter
from spotting.training.training_set import build_training_set, spaced
from tests.support import synth as _synth

G = [f"G{i}" for i in range(1, 7)]


@pytest.fixture(scope="module")
def lib():
    return _synth.shapes(7)


@pytest.fixture(scope="module")
def demos(lib):
    return _synth.demonstrations(G, lib, reps=4, seed=2)


def _hold_accuracy(spotter, rec):
    spots = spotter.run(rec)
    hold = rec.phase == Phase.HOLD
    return np.mean([s.gesture == rec.label_of(i) for i, s in enumerate(spots) if hold[i]])


def test_paper_preset_takes_one_pattern_per_demonstration_and_one_negative_per_movement(demos, lib):
    cfg = SpotterConfig.paper(n_lag=3, epochs=3000)
    spotter, summary = train_spotter([demos], cfg)
    ts = build_training_set([demos], 3)
    n_moves = len(ts.movement_runs())
    assert summary.gesture_classes == tuple(G) and spotter.net2 is None
    assert summary.n_patterns_net1 == 4 * len(G) + n_moves and summary.n_negatives_net1 == n_moves
    assert summary.net1.trainer == "backprop" and summary.net1.epochs == 3000
    assert _hold_accuracy(spotter, _synth.stream(G * 2, lib, seed=9)) > 0.9


def test_training_is_deterministic_for_a_seed(demos):
    cfg = SpotterConfig.ours(epochs=60, random_shapes=200)
    a, _ = train_spotter([demos], cfg)
    b, _ = train_spotter([demos], cfg)
    c, _ = train_spotter([demos], cfg.replace(seed=1))
    np.testing.assert_array_equal(a.net1.params, b.net1.params)
    np.testing.assert_array_equal(a.net2.params, b.net2.params)
    assert not np.array_equal(a.net1.params, c.net1.params)


def test_ours_trains_net2_on_mined_and_random_nongestures(demos, lib):
    spotter, summary = train_spotter([demos], SpotterConfig.ours(epochs=200, random_shapes=500))
    assert spotter.net2 is not None and summary.net2 is not None
    assert any(c.startswith("RAND") for c in spotter.nongesture_classes)
    assert len([c for c in spotter.nongesture_classes if c.startswith("RAND")]) <= 8
    assert summary.net1.trainer == "irprop+"
    assert any(n.startswith("random: kept") for n in summary.notes)
    assert _hold_accuracy(spotter, _synth.stream(G * 2, lib, seed=9)) > 0.8


def test_labelled_nongesture_classes_named_in_meta_go_to_net2(lib):
    rec = _synth.demonstrations(G[:3] + ["G7"], lib, reps=3, meta={"nongesture_classes": ["G7"]})
    spotter, summary = train_spotter(
        [rec], SpotterConfig.paper(epochs=500, nongestures="manual"), manual_picks=()
    )
    assert "G7" not in spotter.gesture_classes and spotter.nongesture_classes == ("G7",)
    spotter0, _ = train_spotter([rec], SpotterConfig.paper(epochs=200))
    assert spotter0.gesture_classes == tuple(G[:3]) and spotter0.net2 is None


def test_gesture_subset_and_errors(demos, lib):
    spotter, _ = train_spotter([demos], SpotterConfig.paper(epochs=200), gestures=["G2", "G1"])
    assert spotter.gesture_classes == ("G2", "G1")
    with pytest.raises(TrainingDataError, match="gesture class\\(es\\) G9 have no hold samples"):
        train_spotter([demos], SpotterConfig.paper(epochs=10), gestures=["G1", "G9"])
    rest = demos.select(demos.phase != Phase.HOLD)
    with pytest.raises(TrainingDataError, match="no gesture holds in the training data"):
        train_spotter([rest], SpotterConfig.paper(epochs=10))
    with pytest.raises(TrainingDataError, match="no recordings given"):
        train_spotter([], SpotterConfig.paper())


def test_progress_reports_each_net(demos):
    seen = []
    train_spotter(
        [demos],
        SpotterConfig.ours(epochs=100, random_shapes=200),
        progress=lambda stage, e, n, loss: seen.append((stage, e, n)),
    )
    assert ("net1", 100, 100) in seen and ("net2", 100, 100) in seen


def test_runs_know_their_neighbouring_holds(lib):
    rec = _synth.stream(["G1", "G2"], lib, hold=10, transition=5)
    ts = build_training_set([rec], 1)
    kinds = [(r.phase, r.label, r.prev_label, r.next_label) for r in ts.runs]
    assert kinds == [
        (Phase.REST, None, None, "G1"),
        (Phase.TRANSITION, None, None, "G1"),
        (Phase.HOLD, "G1", None, "G2"),
        (Phase.TRANSITION, None, "G1", "G2"),
        (Phase.HOLD, "G2", "G1", None),
        (Phase.TRANSITION, None, "G2", None),
    ]
    assert ts.runs[0].rows.size == 9  # the first sample has no x(t-1)
    assert sum(r.rows.size for r in ts.runs) == ts.features.shape[0] == len(rec) - 1
    assert [r.size for r in ts.transitions("G1", "G2")] == [5]


def test_spaced_picks_evenly_and_handles_edges():
    rows = np.arange(10)
    np.testing.assert_array_equal(spaced(rows, 1), [5])
    np.testing.assert_array_equal(spaced(rows, 2), [2, 7])
    np.testing.assert_array_equal(spaced(rows, 0), [])
    np.testing.assert_array_equal(spaced(rows, -1), rows)
    np.testing.assert_array_equal(spaced(rows, 20), rows)


def test_mining_keeps_only_false_accepts_of_gestures_other_than_the_neighbours():
    lib = _synth.shapes(3, seed=5)
    lib["G2"] = 0.5 * (lib["G1"] + lib["G3"])  # the G1 -> G3 movement passes straight through G2
    demos = _synth.demonstrations(["G1", "G2", "G3"], lib, reps=4, seed=6)
    free = _synth.stream(["G1", "G3"] * 4, lib, transition=40, seed=7)
    cfg = SpotterConfig.ours(
        epochs=200, nongestures="mined", negatives_per_transition=0, min_active_k=1
    )
    spotter, summary = train_spotter([demos, free], cfg)
    assert spotter.net2 is not None and all(
        c.startswith("MINED") for c in spotter.nongesture_classes
    )
    note = next(n for n in summary.notes if n.startswith("mined:"))
    n_fa = int(note.split()[1])
    ts = build_training_set([demos, free], cfg.n_lag)
    assert 0 < n_fa < ts.movement_rows().size
    # mined = accepted as a gesture that is neither the hold just left nor the next one
    expected = 0
    accepted_total = 0
    for run in ts.movement_runs():
        y1, _ = spotter.net_outputs(ts.features[run.rows])
        names = [spotter.gesture_classes[k] for k in y1.argmax(1)]
        ok = y1.max(1) >= cfg.accept_threshold
        accepted_total += int(ok.sum())
        expected += sum(
            1
            for a, g in zip(ok, names, strict=True)
            if a and g not in (run.prev_label, run.next_label)
        )
    assert n_fa == expected and n_fa < accepted_total


def test_cross_fitted_mining_scores_each_movement_with_a_net_that_never_saw_it():
    lib = _synth.shapes(3, seed=5)
    lib["G2"] = 0.5 * (lib["G1"] + lib["G3"])
    demos = _synth.demonstrations(["G1", "G2", "G3"], lib, reps=4, seed=6)
    free = _synth.stream(["G1", "G3"] * 4, lib, transition=40, seed=7)
    cfg = SpotterConfig.ours(
        epochs=150, nongestures="mined", negatives_per_transition=4, mining_folds=2
    )
    a, sa = train_spotter([demos, free], cfg)
    b, _ = train_spotter([demos, free], cfg)
    np.testing.assert_array_equal(a.net2.params, b.net2.params)  # deterministic
    _, s1 = train_spotter([demos, free], cfg.replace(mining_folds=1))
    n_fa = [int(next(n for n in s.notes if n.startswith("mined:")).split()[1]) for s in (sa, s1)]
    # the in-sample net was taught these very movements as negatives: it accepts fewer of them
    assert n_fa[0] > n_fa[1]
