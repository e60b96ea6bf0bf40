"""``train_spotter``: both nets of the spotter from labelled recordings, in named steps.

Training patterns (features [x(t), x(t−n)] of :mod:`spotting.features`):

* net 1 — every hold of a gesture class gives ``patterns_per_hold`` evenly spaced patterns with a
  one-hot target; every transition/rest run gives ``negatives_per_transition`` patterns with an
  all-zero target (the paper's negatives), and so does every non-gesture pattern. Negatives are
  taken from the core of each movement between two holds: the ``negative_edge`` fraction of it
  next to a hold is left out (those samples still look like the gesture).
* net 2 (when ``nongestures`` is not ``NONE``) — the non-gesture patterns with one-hot targets over
  the non-gesture classes; the gesture patterns of net 1 with all-zero targets.

A class is a non-gesture when a recording's meta names it
(:func:`~spotting.training.nongestures.named_nongesture_classes`) or the ``nongesture_classes``
argument does; its labelled samples are positives of net 2 (they are added to any
manual/mined/random classes). For ``MINED`` net 1 is trained first, then run over every transition
and rest sample of the training recordings; its false accepts — samples it accepts as a gesture
other than the hold just left or the hold about to be reached — become net 2's classes (k-means,
≤ K). With ``mining_folds`` = F > 1 the movements are split into F folds and each fold is scored
by an auxiliary net 1 trained without that fold's negatives: a net scoring the very transitions it
was taught to reject finds almost nothing. Measured on the simulated glove (user 1, demonstrations
+ free session): in-sample mining found 17 false accepts in 35 144 movement samples, 2 folds found
105 — but net 2 then also vetoed real holds that look the same (mean RR 82.2 % against 90.6 %
without net 2, insertions 52 against 56 per 1 000 gestures), so ``ours`` keeps F = 1.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from glove.io.recording import Phase, Recording
from spotting.config import NonGestures, SpotterConfig
from spotting.features import Scaler
from spotting.spotter import Spotter
from spotting.stillness import fit_max_speed, speeds_deg_s
from spotting.training.nongestures import PAPER_PICKS, NonGestureSet, named_nongesture_classes
from spotting.training.steps import (
    TrainProgress,
    gesture_classes,
    gesture_patterns,
    mine_nongestures,
    named_nongestures,
    nongestures_before_net1,
    train_net,
)
from spotting.training.trainers import TrainReport
from spotting.training.training_set import build_training_set


@dataclass(frozen=True, eq=False)
class TrainingSummary:
    """What :func:`train_spotter` did.

    Attributes:
        gesture_classes: net 1's classes.
        nongesture_classes: net 2's classes (empty without net 2).
        n_patterns_net1: net 1's training patterns (positives + negatives).
        n_negatives_net1: of those, all-zero-target patterns.
        n_patterns_net2: net 2's training patterns (0 without net 2).
        net1: net 1's :class:`TrainReport`.
        net2: net 2's report, or ``None``.
        seconds: total training time [s] (wall clock).
        notes: how the non-gestures were obtained.
    """

    gesture_classes: tuple[str, ...]
    nongesture_classes: tuple[str, ...]
    n_patterns_net1: int
    n_negatives_net1: int
    n_patterns_net2: int
    net1: TrainReport
    net2: TrainReport | None
    seconds: float
    notes: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict:
        return {
            "gesture_classes": list(self.gesture_classes),
            "nongesture_classes": list(self.nongesture_classes),
            "n_patterns_net1": self.n_patterns_net1,
            "n_negatives_net1": self.n_negatives_net1,
            "n_patterns_net2": self.n_patterns_net2,
            "net1": self.net1.to_dict(),
            "net2": None if self.net2 is None else self.net2.to_dict(),
            "seconds": self.seconds,
            "notes": list(self.notes),
        }


def hold_speeds(
    recordings: Sequence[Recording], classes: Sequence[str], config: SpotterConfig
) -> np.ndarray:
    """The hand speed (:func:`~spotting.stillness.speeds_deg_s`, the gate's window) at every hold
    sample of a gesture class whose whole window lies in the hold."""
    w = config.stillness_window
    out = []
    for r in recordings:
        if not r.has_truth or len(r) <= w:
            continue
        codes = [i for i, c in enumerate(r.class_names) if c in set(classes)]
        held = (np.asarray(r.phase) == Phase.HOLD) & np.isin(np.asarray(r.label), codes)
        whole = held.copy()
        for k in range(1, w + 1):  # the sample w steps back is in the same hold too
            whole[k:] &= held[:-k] & (np.asarray(r.label)[k:] == np.asarray(r.label)[:-k])
        whole[:w] = False
        out.append(speeds_deg_s(r.t, r.angles, w)[whole])
    return np.concatenate(out) if out else np.zeros(0)


def train_spotter(
    recordings: Sequence[Recording],
    config: SpotterConfig,
    *,
    progress: TrainProgress | None = None,
    gestures: Sequence[str] | None = None,
    nongesture_classes: Sequence[str] = (),
    manual_picks: Sequence[tuple[str, str, Sequence[float]]] = PAPER_PICKS,
) -> tuple[Spotter, TrainingSummary]:
    """Train a :class:`Spotter` on labelled recordings.

    The steps: the training set and its classes (:func:`gesture_classes`), net 1's patterns
    (:func:`gesture_patterns`), the non-gestures known before net 1
    (:func:`named_nongestures`, :func:`nongestures_before_net1`), net 1, the mined non-gestures
    (:func:`mine_nongestures`), net 2, and the spotter with its minimum-active filter.

    Args:
        recordings: labelled recordings (``label`` and ``phase`` ground truth).
        config: the settings, e.g. ``SpotterConfig.paper()`` or ``SpotterConfig.ours()``.
        progress: optional ``progress(stage, epoch, epochs, mean_loss)``.
        gestures: restrict net 1 to these classes (default: every held class that is not a
            non-gesture).
        nongesture_classes: labelled classes to treat as non-gestures (besides those the
            recordings' meta names,
            :func:`~spotting.training.nongestures.named_nongesture_classes`).
        manual_picks: the transitions sampled for manual non-gestures (default: the paper's).

    Raises:
        TrainingDataError: no labelled holds, an unknown class in ``gestures``, a pick with no data.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    r_init1, r_mine, r_rand, r_man, r_init2 = rng.spawn(5)
    mode = config.nongestures

    # 1. the training set and its classes
    ts = build_training_set(recordings, config.n_lag)
    named_classes = set(nongesture_classes)
    for r in recordings:
        named_classes |= set(named_nongesture_classes(r.meta))
    classes, named_held = gesture_classes(ts, named_classes, gestures, n_recordings=len(recordings))

    # 2.-3. net 1's patterns and the non-gestures known before training
    pats = gesture_patterns(ts, classes, config)
    named = named_nongestures(ts, named_held, config)
    scaler = Scaler.fit(np.concatenate([pats.x_pos, ts.features[pats.neg_rows]]))
    ng_pre = nongestures_before_net1(ts, pats, named, scaler, config, manual_picks, r_man, r_rand)

    # 4. net 1: holds one-hot; movements, non-gestures (or, without net 2, named ones) all zero
    other_neg = np.concatenate(
        [ng_pre.features, named.features if not mode else named.features[:0]]
    )
    x_neg = np.concatenate([ts.features[pats.neg_rows], other_neg])
    x1 = scaler.transform(np.concatenate([pats.x_pos, x_neg]))
    y1 = np.concatenate([pats.y_pos, np.full(x_neg.shape[0], -1)])
    net1, rep1 = train_net("net1", x1, y1, len(classes), config, r_init1, progress)

    # 5. the mined non-gestures
    sets = [ng_pre]
    if NonGestures.MINED in mode:
        sets.append(mine_nongestures(ts, pats, net1, other_neg, scaler, config, r_mine))
    ng = NonGestureSet.merge(sets)
    notes = tuple(n for n in ng.notes if n)

    # 6. net 2: non-gestures one-hot, net 1's gesture patterns all zero
    net2 = rep2 = None
    n2 = 0
    if mode and len(ng):
        x2 = scaler.transform(np.concatenate([ng.features, pats.x_pos]))
        y2 = np.concatenate([ng.labels, np.full(pats.x_pos.shape[0], -1)])
        net2, rep2 = train_net("net2", x2, y2, len(ng.class_names), config, r_init2, progress)
        n2 = x2.shape[0]
    elif mode:
        notes += ("no non-gesture patterns: the spotter has no net 2",)

    # 7. the stillness gate's threshold, from the speed on the training holds
    if config.stillness_window and not config.stillness_deg_s:
        config = config.replace(
            stillness_deg_s=fit_max_speed(
                hold_speeds(recordings, classes, config), config.stillness_scale
            )
        )
        notes += (f"stillness gate: {config.stillness_deg_s:.1f} deg/s",)

    # 8. the spotter; its minimum-active filter takes k and m from the config
    summary = TrainingSummary(
        gesture_classes=classes,
        nongesture_classes=ng.class_names if net2 is not None else (),
        n_patterns_net1=x1.shape[0],
        n_negatives_net1=x_neg.shape[0],
        n_patterns_net2=n2,
        net1=rep1,
        net2=rep2,
        seconds=time.perf_counter() - t0,
        notes=notes,
    )
    spotter = Spotter(
        net1,
        classes,
        scaler,
        config,
        net2,
        summary.nongesture_classes,
        meta={"training": summary.to_dict()},
    )
    return spotter, summary
