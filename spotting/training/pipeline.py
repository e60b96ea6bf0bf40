"""``train_spotter``: both nets of the spotter from labelled recordings.

Training patterns (features [x(t), x(t−n)] of :mod:`spotting.features`):

* net 1 — every hold of a gesture class gives ``patterns_per_hold`` evenly spaced patterns with a
  one-hot target; every transition/rest run gives ``negatives_per_transition`` patterns with an
  all-zero target (the paper's negatives), and so does every non-gesture pattern. Negatives are taken
  from the core of each movement between two holds: the ``negative_edge`` fraction of it next to a
  hold is left out (those samples still look like the gesture).
* net 2 (when ``nongestures`` is not ``"none"``) — the non-gesture patterns with one-hot targets over
  the non-gesture classes; the gesture patterns of net 1 with all-zero targets.

A class is a non-gesture when it is named in a recording's ``meta["nongesture_classes"]`` (or
``meta["non_gesture_classes"]``, as :func:`glove.datasets.uc2017.to_recording` writes it) or in the
``nongesture_classes`` argument; its labelled samples are positives of net 2 (they are added to any
manual/mined/random classes). For ``"mined"`` net 1 is trained first, then run over every transition and
rest sample of the training recordings; its false accepts — samples it accepts as a gesture other than
the hold just left or the hold about to be reached — become net 2's classes (k-means, ≤ K). With
``mining_folds`` = F > 1 the movements are split into F folds and each fold is scored by an
auxiliary net 1 trained without that fold's negatives: a net scoring the very transitions it was taught
to reject finds almost nothing. Measured on the simulated glove (user 1, demonstrations + free session):
in-sample mining found 17 false accepts in 35 144 movement samples, 2 folds found 105 — but net 2 then
also vetoed real holds that look the same (mean RR 82.2 % against 90.6 % without net 2, insertions 52
against 56 per 1 000 gestures), so ``ours`` keeps F = 1.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from glove.io.recording import Recording
from spotting.config import NonGestures, SpotterConfig, Trainer
from spotting.errors import TrainingDataError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.spotter import Spotter
from spotting.training.nongestures import (
    PAPER_PICKS,
    NonGestureSet,
    manual_nongestures,
    mined_nongestures,
    named_nongesture_classes,
    random_nongestures,
)
from spotting.training.trainers import BackpropMomentum, IRpropPlus, TrainReport
from spotting.training.training_set import TrainingSet, build_training_set, spaced

log = logging.getLogger(__name__)

TrainProgress = Callable[[str, int, int, float], None]
"""``progress(stage, epoch, epochs, mean_loss)`` with stage ``"net1"`` or ``"net2"``."""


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


def make_trainer(config: SpotterConfig, progress: Callable[[int, int, float], None] | None = None):
    """The trainer ``config`` asks for: the paper's backprop or iRprop+ (``"fast"``)."""
    if config.trainer is Trainer.BACKPROP:
        return BackpropMomentum(config.alpha, config.beta, config.epochs, progress=progress)
    return IRpropPlus(config.epochs, weight_decay=config.weight_decay, progress=progress)


def _one_hot(labels: np.ndarray, k: int) -> np.ndarray:
    t = np.zeros((labels.shape[0], k))
    pos = labels >= 0
    t[np.flatnonzero(pos), labels[pos]] = 1.0
    return t


def _train(
    stage: str,
    x: np.ndarray,
    labels: np.ndarray,
    k: int,
    config: SpotterConfig,
    rng: np.random.Generator,
    progress: TrainProgress | None,
) -> tuple[MLP, TrainReport]:
    net = MLP(k, rng, n_in=x.shape[1], n_hidden=config.hidden)
    cb = None if progress is None else (lambda e, n, loss: progress(stage, e, n, loss))
    report = make_trainer(config, cb).fit(net, x, _one_hot(labels, k), rng)
    log.info(
        "%s: %d patterns, %d classes, mean loss %.4g after %d epochs (%.2f s)",
        stage,
        x.shape[0],
        k,
        report.final_loss,
        report.epochs,
        report.seconds,
    )
    return net, report


def _movement_groups(ts: TrainingSet) -> list[int]:
    """For each of ``ts.movement_runs()``, the index of the whole movement (between the same two holds
    of one recording) it belongs to."""
    keys: dict[tuple[int, int], int] = {}
    return [keys.setdefault((r.recording, r.gap), len(keys)) for r in ts.movement_runs()]


def _movement_cores(ts: TrainingSet, edge: float) -> list[tuple[np.ndarray, int]]:
    """Rows of each movement run without the fraction ``edge`` of the whole movement next to a hold,
    with the index of that movement.

    The movement between two holds (transition, rest, transition) starts and ends at the gestures
    themselves; its samples next to a hold are still (or already) that gesture and must not be taught
    as negatives.
    """
    out: list[tuple[np.ndarray, int]] = []
    groups: dict[int, list] = {}
    for r, g in zip(ts.movement_runs(), _movement_groups(ts), strict=True):
        groups.setdefault(g, []).append(r)
    for g, runs in groups.items():
        rows = np.concatenate([r.rows for r in runs])
        n = rows.size
        lo = int(round(edge * n)) if runs[0].prev_label is not None else 0
        hi = n - (int(round(edge * n)) if runs[-1].next_label is not None else 0)
        keep = rows[lo : max(lo, hi)]
        for r in runs:
            core = r.rows[np.isin(r.rows, keep)]
            if core.size:
                out.append((core, g))
    return out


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

    Args:
        recordings: labelled recordings (``label`` and ``phase`` ground truth).
        config: the settings, e.g. ``SpotterConfig.paper()`` or ``SpotterConfig.ours()``.
        progress: optional ``progress(stage, epoch, epochs, mean_loss)``.
        gestures: restrict net 1 to these classes (default: every held class that is not a non-gesture).
        nongesture_classes: labelled classes to treat as non-gestures (besides ``meta["nongesture_classes"]``).
        manual_picks: the transitions sampled for ``nongestures="manual"`` (default: the paper's).

    Raises:
        TrainingDataError: no labelled holds, an unknown class in ``gestures``, a pick with no data.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    r_init1, r_mine, r_rand, r_man, r_init2 = rng.spawn(5)
    ts = build_training_set(recordings, config.n_lag)
    ng_named = set(nongesture_classes)
    for r in recordings:
        ng_named |= set(named_nongesture_classes(r.meta))
    held = []
    for run in ts.hold_runs():
        if run.label not in held and run.rows.size:
            held.append(run.label)
    if gestures is None:
        classes = tuple(c for c in ts.class_names if c in held and c not in ng_named)
    else:
        classes = tuple(gestures)
        missing = [c for c in classes if c not in held]
        if missing:
            raise TrainingDataError(
                f"gesture class(es) {', '.join(missing)} have no hold samples in the training data "
                f"(held classes: {', '.join(held) or 'none'})"
            )
    if not classes:
        raise TrainingDataError(
            "no gesture holds in the training data: expected samples with a class label and phase HOLD "
            f"(recordings: {len(recordings)}, classes named: {', '.join(ts.class_names) or 'none'})"
        )
    index = {c: i for i, c in enumerate(classes)}

    # --- net 1 patterns: holds (one-hot) and movements (all zero)
    pos_rows, pos_lab = [], []
    for run in ts.hold_runs():
        if run.label in index:
            rows = spaced(run.rows, config.patterns_per_hold)
            pos_rows.append(rows)
            pos_lab.append(np.full(rows.size, index[run.label]))
    cores = _movement_cores(ts, config.negative_edge)
    neg_rows = [spaced(rows, config.negatives_per_transition) for rows, _ in cores]
    neg_group = np.concatenate(
        [np.full(r.size, g) for r, (_, g) in zip(neg_rows, cores, strict=True)]
        or [np.zeros(0, int)]
    )
    pos_rows_a = np.concatenate(pos_rows)
    neg_rows_a = np.concatenate(neg_rows) if neg_rows else np.zeros(0, np.int64)
    x_pos = ts.features[pos_rows_a]
    y_pos = np.concatenate(pos_lab)

    # labelled non-gesture classes (named), used for every non-"none" mode
    named_sets = []
    named_ng = [c for c in ts.class_names if c in ng_named and c in held]
    for c in named_ng:
        rows = np.concatenate([spaced(r.rows, config.patterns_per_hold) for r in ts.hold_runs(c)])
        named_sets.append(NonGestureSet(ts.features[rows], np.zeros(rows.size, np.int64), (c,)))
    named = NonGestureSet.merge(named_sets) if named_sets else NonGestureSet.empty()

    scaler = Scaler.fit(np.concatenate([x_pos, ts.features[neg_rows_a]]))
    mode = config.nongestures
    pre: list[NonGestureSet] = []
    if mode:
        pre.append(named)
    if NonGestures.MANUAL in mode:
        pre.append(manual_nongestures(ts, manual_picks, r_man))
    if NonGestures.RANDOM in mode:
        # at most twice as many shapes as gesture patterns: more would swamp both nets (each sees
        # them, as positives or as all-zero negatives, against the gestures)
        n_shapes = min(config.random_shapes, 2 * int(y_pos.size))
        pre.append(
            random_nongestures(ts, classes, scaler, n_shapes, config.max_nongesture_classes, r_rand)
        )
    ng_pre = NonGestureSet.merge(pre) if pre else NonGestureSet.empty()

    x_neg = np.concatenate(
        [
            ts.features[neg_rows_a],
            ng_pre.features,
            named.features if not mode else named.features[:0],
        ]
    )
    x1 = scaler.transform(np.concatenate([x_pos, x_neg]))
    y1 = np.concatenate([y_pos, np.full(x_neg.shape[0], -1)])
    net1, rep1 = _train("net1", x1, y1, len(classes), config, r_init1, progress)
    x_other_neg = np.concatenate(  # the negatives that are not movement samples
        [ng_pre.features, named.features if not mode else named.features[:0]]
    )

    sets = [ng_pre]
    if NonGestures.MINED in mode:
        runs = ts.movement_runs()
        mv = np.concatenate([r.rows for r in runs]) if runs else np.zeros(0, np.int64)
        if mv.size:
            folds = config.mining_folds
            if folds <= 1:  # in-sample: the final net 1 over the movements it was trained on
                y = net1.forward(scaler.transform(ts.features[mv]))
            else:  # cross-fitted: each movement is scored by a net 1 that never saw it
                run_group = np.concatenate(
                    [
                        np.full(r.rows.size, g)
                        for r, g in zip(runs, _movement_groups(ts), strict=True)
                    ]
                )
                y = np.zeros((mv.size, len(classes)))
                for f in range(folds):
                    keep = neg_group % folds != f
                    xf = scaler.transform(
                        np.concatenate([x_pos, ts.features[neg_rows_a[keep]], x_other_neg])
                    )
                    yf = np.concatenate([y_pos, np.full(xf.shape[0] - y_pos.size, -1)])
                    aux, _ = _train(
                        f"mining fold {f + 1}", xf, yf, len(classes), config, r_mine, None
                    )
                    sel = run_group % folds == f
                    y[sel] = aux.forward(scaler.transform(ts.features[mv[sel]]))
            c = y.argmax(axis=1)
            accepted = y[np.arange(mv.size), c] >= config.accept_threshold
            # A movement sample accepted as the gesture just left or about to be reached is no error (the
            # hand is still, or already, there); only other gestures are false accepts worth mining.
            names = np.array(classes, dtype=object)[c]
            prev = np.concatenate([np.full(r.rows.size, r.prev_label, dtype=object) for r in runs])
            nxt = np.concatenate([np.full(r.rows.size, r.next_label, dtype=object) for r in runs])
            accepted &= (names != prev) & (names != nxt)
            sets.append(
                mined_nongestures(
                    ts.features[mv], accepted, scaler, config.max_nongesture_classes, r_mine
                )
            )
        else:
            sets.append(
                NonGestureSet.empty("mined: no transition or rest samples in the training data")
            )
    ng = NonGestureSet.merge(sets)
    notes = tuple(n for n in ng.notes if n)

    net2 = rep2 = None
    n2 = 0
    if mode and len(ng):
        x2 = scaler.transform(np.concatenate([ng.features, x_pos]))
        y2 = np.concatenate([ng.labels, np.full(x_pos.shape[0], -1)])
        net2, rep2 = _train("net2", x2, y2, len(ng.class_names), config, r_init2, progress)
        n2 = x2.shape[0]
    elif mode:
        notes += ("no non-gesture patterns: the spotter has no net 2",)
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
