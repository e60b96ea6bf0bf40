"""The steps of :func:`spotting.training.pipeline.train_spotter`, one function each.

1. :func:`gesture_classes`: net 1's classes and the held classes named non-gestures;
2. :func:`gesture_patterns`: net 1's hold patterns and movement negatives;
3. :func:`named_nongestures`, :func:`nongestures_before_net1`: the non-gestures known before
   net 1 is trained (named, manual, random);
4. and 6. :func:`train_net`: one net on one-hot / all-zero targets with the configured trainer;
5. :func:`mine_nongestures`: net 1's false accepts on the training movements.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from spotting.config import NonGestures, SpotterConfig, Trainer
from spotting.errors import TrainingDataError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.training.nongestures import (
    NonGestureSet,
    manual_nongestures,
    mined_nongestures,
    random_nongestures,
)
from spotting.training.trainers import BackpropMomentum, IRpropPlus, TrainReport
from spotting.training.training_set import TrainingSet, spaced

log = logging.getLogger(__name__)

TrainProgress = Callable[[str, int, int, float], None]
"""``progress(stage, epoch, epochs, mean_loss)`` with stage ``"net1"`` or ``"net2"``."""


def make_trainer(
    config: SpotterConfig, progress: Callable[[int, int, float], None] | None = None
) -> BackpropMomentum | IRpropPlus:
    """The trainer ``config`` asks for: the paper's backprop (in ``config.backprop_mode``) or
    iRprop+ (``"fast"``)."""
    if config.trainer is Trainer.BACKPROP:
        return BackpropMomentum(
            config.alpha, config.beta, config.epochs, mode=config.backprop_mode, progress=progress
        )
    return IRpropPlus(config.epochs, weight_decay=config.weight_decay, progress=progress)


def one_hot(labels: np.ndarray, k: int) -> np.ndarray:
    """(N, k) targets: row i one-hot at ``labels[i]``, all zero where ``labels[i]`` is -1."""
    t = np.zeros((labels.shape[0], k))
    pos = labels >= 0
    t[np.flatnonzero(pos), labels[pos]] = 1.0
    return t


def train_net(
    stage: str,
    x: np.ndarray,
    labels: np.ndarray,
    k: int,
    config: SpotterConfig,
    rng: np.random.Generator,
    progress: TrainProgress | None,
) -> tuple[MLP, TrainReport]:
    """Steps 4 and 6, one net: ``k`` sigmoid outputs trained on ``x`` with one-hot targets
    (``labels`` -1: all zero), initial weights from ``rng``; ``stage`` names it in the log and in
    ``progress``."""
    net = MLP(k, rng, n_in=x.shape[1], n_hidden=config.hidden)
    cb = None if progress is None else (lambda e, n, loss: progress(stage, e, n, loss))
    report = make_trainer(config, cb).fit(net, x, one_hot(labels, k), rng)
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


@dataclass(frozen=True, eq=False)
class GesturePatterns:
    """Net 1's patterns from the holds and movements of a training set.

    Attributes:
        classes: net 1's gesture classes, in output order.
        x_pos: (P, 44) unscaled features of the hold patterns.
        y_pos: (P,) their class index into ``classes``.
        neg_rows: rows (into the training set's features) of the movement negatives.
        neg_group: (len(neg_rows),) the movement each negative was taken from.
    """

    classes: tuple[str, ...]
    x_pos: np.ndarray = field(repr=False)
    y_pos: np.ndarray = field(repr=False)
    neg_rows: np.ndarray = field(repr=False)
    neg_group: np.ndarray = field(repr=False)


def gesture_classes(
    ts: TrainingSet, named: set[str], gestures: Sequence[str] | None, *, n_recordings: int
) -> tuple[tuple[str, ...], list[str]]:
    """Step 1, the training set's classes: net 1's gestures and the held classes named
    non-gestures.

    Args:
        ts: the training set.
        named: classes named non-gestures (by the recordings' meta or the caller).
        gestures: net 1's classes, or ``None`` for every held class that is not named.
        n_recordings: how many recordings ``ts`` was built from (for the error message).

    Returns:
        (net 1's classes, the held named non-gesture classes in class order).

    Raises:
        TrainingDataError: a class in ``gestures`` has no hold, or there is no gesture hold.
    """
    held: list[str] = []
    for run in ts.hold_runs():
        if run.label is not None and run.label not in held and run.rows.size:
            held.append(run.label)
    if gestures is None:
        classes = tuple(c for c in ts.class_names if c in held and c not in named)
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
            "no gesture holds in the training data: expected samples with a class label and phase "
            f"HOLD (recordings: {n_recordings}, classes named: "
            f"{', '.join(ts.class_names) or 'none'})"
        )
    return classes, [c for c in ts.class_names if c in named and c in held]


def gesture_patterns(
    ts: TrainingSet, classes: tuple[str, ...], config: SpotterConfig
) -> GesturePatterns:
    """Step 2, net 1's own patterns: ``patterns_per_hold`` per hold (one-hot targets) and
    ``negatives_per_transition`` per movement run from its core (all-zero targets)."""
    index = {c: i for i, c in enumerate(classes)}
    pos_rows, pos_lab = [], []
    for run in ts.hold_runs():
        if run.label in index:
            rows = spaced(run.rows, config.patterns_per_hold)
            pos_rows.append(rows)
            pos_lab.append(np.full(rows.size, index[run.label]))
    cores = ts.movement_cores(config.negative_edge)
    neg_rows = [spaced(rows, config.negatives_per_transition) for rows, _ in cores]
    neg_group = np.concatenate(
        [np.full(r.size, g) for r, (_, g) in zip(neg_rows, cores, strict=True)]
        or [np.zeros(0, int)]
    )
    return GesturePatterns(
        classes=classes,
        x_pos=ts.features[np.concatenate(pos_rows)],
        y_pos=np.concatenate(pos_lab),
        neg_rows=np.concatenate(neg_rows) if neg_rows else np.zeros(0, np.int64),
        neg_group=neg_group,
    )


def named_nongestures(
    ts: TrainingSet, named: Sequence[str], config: SpotterConfig
) -> NonGestureSet:
    """Step 3a, the labelled non-gesture classes: ``patterns_per_hold`` patterns of each of their
    holds, one class each."""
    sets = []
    for c in named:
        rows = np.concatenate([spaced(r.rows, config.patterns_per_hold) for r in ts.hold_runs(c)])
        sets.append(NonGestureSet(ts.features[rows], np.zeros(rows.size, np.int64), (c,)))
    return NonGestureSet.merge(sets) if sets else NonGestureSet.empty()


def nongestures_before_net1(
    ts: TrainingSet,
    pats: GesturePatterns,
    named: NonGestureSet,
    scaler: Scaler,
    config: SpotterConfig,
    manual_picks: Sequence[tuple[str, str, Sequence[float]]],
    r_man: np.random.Generator,
    r_rand: np.random.Generator,
) -> NonGestureSet:
    """Step 3b, the non-gestures known before net 1 is trained: the named classes, the manual
    picks and the random hand shapes that ``config.nongestures`` asks for (empty for ``NONE``).

    They are net 1's negatives as well as net 2's positives.
    """
    mode = config.nongestures
    pre: list[NonGestureSet] = []
    if mode:
        pre.append(named)
    if NonGestures.MANUAL in mode:
        pre.append(manual_nongestures(ts, manual_picks, r_man))
    if NonGestures.RANDOM in mode:
        # at most twice as many shapes as gesture patterns: more would swamp both nets (each sees
        # them, as positives or as all-zero negatives, against the gestures)
        n_shapes = min(config.random_shapes, 2 * int(pats.y_pos.size))
        pre.append(
            random_nongestures(
                ts, pats.classes, scaler, n_shapes, config.max_nongesture_classes, r_rand
            )
        )
    return NonGestureSet.merge(pre) if pre else NonGestureSet.empty()


def mine_nongestures(
    ts: TrainingSet,
    pats: GesturePatterns,
    net1: MLP,
    other_negatives: np.ndarray,
    scaler: Scaler,
    config: SpotterConfig,
    r_mine: np.random.Generator,
) -> NonGestureSet:
    """Step 5, the mined non-gestures: the movement samples net 1 accepts as a gesture other than
    the hold just left or the hold about to be reached, clustered.

    With ``mining_folds`` = F > 1 each movement is scored by an auxiliary net 1 trained without
    that fold's negatives (``other_negatives``: net 1's negatives that are not movement samples).
    """
    runs = ts.movement_runs()
    mv = ts.movement_rows()
    if not mv.size:
        return NonGestureSet.empty("mined: no transition or rest samples in the training data")
    k = len(pats.classes)
    folds = config.mining_folds
    if folds <= 1:  # in-sample: the final net 1 over the movements it was trained on
        y = net1.forward(scaler.transform(ts.features[mv]))
    else:  # cross-fitted: each movement is scored by a net 1 that never saw it
        run_group = np.concatenate(
            [np.full(r.rows.size, g) for r, g in zip(runs, ts.movement_groups(), strict=True)]
        )
        y = np.zeros((mv.size, k))
        for f in range(folds):
            keep = pats.neg_group % folds != f
            xf = scaler.transform(
                np.concatenate([pats.x_pos, ts.features[pats.neg_rows[keep]], other_negatives])
            )
            yf = np.concatenate([pats.y_pos, np.full(xf.shape[0] - pats.y_pos.size, -1)])
            aux, _ = train_net(f"mining fold {f + 1}", xf, yf, k, config, r_mine, None)
            sel = run_group % folds == f
            y[sel] = aux.forward(scaler.transform(ts.features[mv[sel]]))
    c = y.argmax(axis=1)
    accepted = y[np.arange(mv.size), c] >= config.accept_threshold
    # A movement sample accepted as the gesture just left or about to be reached is no error (the
    # hand is still, or already, there); only other gestures are false accepts worth mining.
    names = np.array(pats.classes, dtype=object)[c]
    prev = np.concatenate([np.full(r.rows.size, r.prev_label, dtype=object) for r in runs])
    nxt = np.concatenate([np.full(r.rows.size, r.next_label, dtype=object) for r in runs])
    accepted &= (names != prev) & (names != nxt)
    return mined_nongestures(
        ts.features[mv], accepted, scaler, config.max_nongesture_classes, r_mine
    )
