"""Non-gesture classes for net 2: manual picks (the paper's Test 3), mined false accepts, random
hand shapes.

* **manual** — the paper's Test 3: samples picked from marked transitions (by default two in the
  G5→G6 transition, at 1/3 and 2/3 of it, and one in G6→G7, at 1/2), one class per pick. When the
  training data has no such transition, the pick is synthesised on the straight line between the two
  holds' mean shapes (and said so in the notes).
* **mined** — the paper's future work, automatic: net 1 is run over every transition/rest sample of
  the training sessions; the samples it wrongly accepts are clustered by k-means (in scaled feature
  space) into at most K classes.
* **random** — random hand shapes kept away from every gesture: half uniform within the joint ranges
  (static: x(t−n) = x(t)), half on the path between two random gestures' mean shapes, with motion
  (x(t−n) a little earlier on the path) and the gestures' own spread as noise. A shape is kept only
  if it lies outside ``margin`` × the 95th-percentile radius of every gesture's patterns; the kept
  shapes are clustered into at most K classes.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from glove.io.recording import META_NONGESTURE_CLASSES
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG
from spotting.errors import TrainingDataError
from spotting.features import Scaler
from spotting.training.kmeans import kmeans
from spotting.training.training_set import TrainingSet

log = logging.getLogger(__name__)

PAPER_PICKS: tuple[tuple[str, str, tuple[float, ...]], ...] = (
    ("G5", "G6", (1 / 3, 2 / 3)),
    ("G6", "G7", (0.5,)),
)
"""The paper's Test 3 non-gestures: (from gesture, to gesture, fractions of the transition)."""

_LEGACY_META_NONGESTURE_CLASSES = "non_gesture_classes"
"""How :func:`glove.datasets.uc2017.to_recording` spelled the key before; still read."""


def named_nongesture_classes(meta: Mapping[str, object]) -> tuple[str, ...]:
    """The classes a recording's ``meta`` names as non-gestures (key
    :data:`glove.io.recording.META_NONGESTURE_CLASSES`, or its older spelling
    ``non_gesture_classes``), in order, without repeats."""
    names: list[str] = []
    for key in (META_NONGESTURE_CLASSES, _LEGACY_META_NONGESTURE_CLASSES):
        value = meta.get(key) or ()
        if isinstance(value, str) or not isinstance(value, Sequence):
            raise TrainingDataError(
                f"meta[{key!r}] must be a list of class names, got {type(value).__name__}"
            )
        names += [str(c) for c in value if str(c) not in names]
    return tuple(names)


@dataclass(frozen=True, eq=False)
class NonGestureSet:
    """Patterns of non-gesture classes.

    Attributes:
        features: (M, 44) unscaled features.
        labels: (M,) class index into ``class_names``.
        class_names: the non-gesture class names.
        notes: what was done (for the training summary).
    """

    features: np.ndarray = field(repr=False)
    labels: np.ndarray = field(repr=False)
    class_names: tuple[str, ...]
    notes: tuple[str, ...] = ()

    @classmethod
    def empty(cls, note: str = "") -> NonGestureSet:
        return cls(np.zeros((0, 2 * N_SENSORS)), np.zeros(0, np.int64), (), (note,) if note else ())

    def __len__(self) -> int:
        return int(self.labels.shape[0])

    @staticmethod
    def merge(sets: Sequence[NonGestureSet]) -> NonGestureSet:
        feats: list[np.ndarray] = []
        labels: list[np.ndarray] = []
        names: list[str] = []
        notes: list[str] = []
        for s in sets:
            feats.append(s.features)
            labels.append(s.labels + len(names))
            names += list(s.class_names)
            notes += list(s.notes)
        return NonGestureSet(
            np.concatenate(feats), np.concatenate(labels), tuple(names), tuple(notes)
        )


def _hold_means(ts: TrainingSet, label: str) -> np.ndarray | None:
    rows = [r.rows for r in ts.hold_runs(label) if r.rows.size]
    if not rows:
        return None
    return ts.features[np.concatenate(rows), :N_SENSORS].mean(axis=0)


def _hold_spread(ts: TrainingSet, label: str) -> np.ndarray:
    rows = np.concatenate([r.rows for r in ts.hold_runs(label)])
    return ts.features[rows, :N_SENSORS].std(axis=0)


def manual_nongestures(
    ts: TrainingSet,
    picks: Sequence[tuple[str, str, Sequence[float]]] = PAPER_PICKS,
    rng: np.random.Generator | None = None,
    synthesised: int = 20,
) -> NonGestureSet:
    """One class per (from, to, fraction) pick, named ``NG1``, ``NG2``, … in pick order.

    Every transition from a hold of ``from`` to a hold of ``to`` gives the sample at that fraction
    of the transition. Without such transitions, ``synthesised`` patterns are drawn around the point
    at that fraction of the line between the two holds' mean shapes (static, with the holds' spread
    as noise).
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    feats: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    names: list[str] = []
    notes: list[str] = []
    for a, b, fractions in picks:
        transitions = ts.transitions(a, b)
        for frac in fractions:
            if not 0.0 <= float(frac) <= 1.0:
                raise TrainingDataError(
                    f"manual non-gesture pick {a}->{b}: fraction must be in [0, 1], got {frac!r}"
                )
            k = len(names)
            names.append(f"NG{k + 1}")
            if transitions:
                rows = np.array([r[min(int(frac * r.size), r.size - 1)] for r in transitions])
                feats.append(ts.features[rows])
                notes.append(
                    f"NG{k + 1}: {rows.size} samples at {frac:.2f} of the {a}->{b} transitions"
                )
            else:
                ma, mb = _hold_means(ts, a), _hold_means(ts, b)
                if ma is None or mb is None:
                    missing = a if ma is None else b
                    known = sorted({r.label for r in ts.hold_runs() if r.label is not None})
                    raise TrainingDataError(
                        f"manual non-gesture pick {a}->{b}: no hold of {missing} in the "
                        f"training data (classes held: {', '.join(known)})"
                    )
                spread = 0.5 * (_hold_spread(ts, a) + _hold_spread(ts, b))
                x = (
                    ma
                    + float(frac) * (mb - ma)
                    + rng.standard_normal((synthesised, N_SENSORS)) * spread
                )
                feats.append(np.concatenate([x, x], axis=1))
                notes.append(
                    f"NG{k + 1}: no {a}->{b} transition in the data; {synthesised} patterns "
                    f"synthesised at {frac:.2f} of the line between the hold means"
                )
            labels.append(np.full(feats[-1].shape[0], k, dtype=np.int64))
    if not names:
        return NonGestureSet.empty("manual: no picks")
    return NonGestureSet(np.concatenate(feats), np.concatenate(labels), tuple(names), tuple(notes))


def mined_nongestures(
    movement_features: np.ndarray,
    accepted: np.ndarray,
    scaler: Scaler,
    max_classes: int,
    rng: np.random.Generator,
    *,
    min_per_class: int = 3,
    prefix: str = "MINED",
) -> NonGestureSet:
    """Cluster net 1's false accepts on movement samples into at most ``max_classes`` classes.

    Args:
        movement_features: (M, 44) unscaled features of transition/rest samples.
        accepted: (M,) bool, whether net 1 accepted each (a false accept: no gesture is held there).
        scaler: the input scaling (clusters are formed in scaled space).
        max_classes: K.
        min_per_class: clusters are sized so that each has about this many samples at least.
    """
    accepted = np.asarray(accepted, dtype=bool)
    fa = np.asarray(movement_features)[accepted]
    if fa.shape[0] == 0:
        return NonGestureSet.empty(
            f"mined: net 1 accepted none of {accepted.size} movement samples"
        )
    k = max(1, min(max_classes, fa.shape[0] // max(1, min_per_class)))
    _, labels = kmeans(scaler.transform(fa), k, rng)
    n = int(labels.max()) + 1
    names = tuple(f"{prefix}{j + 1}" for j in range(n))
    note = f"mined: {fa.shape[0]} false accepts of {accepted.size} movement samples, {n} clusters"
    return NonGestureSet(fa, labels, names, (note,))


def random_nongestures(
    ts: TrainingSet,
    gesture_classes: Sequence[str],
    scaler: Scaler,
    n_shapes: int,
    max_classes: int,
    rng: np.random.Generator,
    *,
    margin: float = 2.0,
    prefix: str = "RAND",
) -> NonGestureSet:
    """Random hand shapes outside every gesture's neighbourhood, clustered into ≤ ``max_classes``
    classes."""
    centres, radii, means, spreads = [], [], [], []
    for g in gesture_classes:
        rows = np.concatenate([r.rows for r in ts.hold_runs(g)] or [np.zeros(0, np.int64)])
        if rows.size == 0:
            continue
        z = scaler.transform(ts.features[rows])
        c = z.mean(0)
        centres.append(c)
        radii.append(max(float(np.percentile(np.linalg.norm(z - c, axis=1), 95)), 1e-6))
        means.append(ts.features[rows, :N_SENSORS].mean(0))
        spreads.append(ts.features[rows, :N_SENSORS].std(0))
    if not centres:
        raise TrainingDataError("random non-gestures: no gesture holds to keep away from")
    centres_a, radii_a = np.array(centres), np.array(radii)
    n_uniform = n_shapes // 2
    n_path = n_shapes - n_uniform
    u = rng.uniform(RANGE_LO_DEG, RANGE_HI_DEG, (n_uniform, N_SENSORS))
    uniform = np.concatenate([u, u], axis=1)
    m = len(means)
    i = rng.integers(m, size=n_path)
    j = (i + rng.integers(1, m, size=n_path)) % m if m > 1 else i
    means_a, spreads_a = np.array(means), np.array(spreads)
    f = rng.uniform(0.15, 0.85, (n_path, 1))
    back = np.clip(f - rng.uniform(-0.2, 0.2, (n_path, 1)), 0.0, 1.0) if ts.n_lag else f
    noise = rng.standard_normal((n_path, N_SENSORS)) * 0.5 * (spreads_a[i] + spreads_a[j])
    now = means_a[i] + f * (means_a[j] - means_a[i]) + noise
    before = means_a[i] + back * (means_a[j] - means_a[i]) + noise
    path = np.concatenate([now, before], axis=1)
    cand = np.concatenate([uniform, path])
    z = scaler.transform(cand)
    d = np.sqrt(np.maximum(((z[:, None, :] - centres_a[None]) ** 2).sum(-1), 0.0))
    keep = np.all(d > margin * radii_a[None, :], axis=1)
    kept = cand[keep]
    if kept.shape[0] == 0:
        return NonGestureSet.empty(f"random: none of {n_shapes} shapes lay away from every gesture")
    k = max(1, min(max_classes, kept.shape[0] // 3))
    _, labels = kmeans(z[keep], k, rng)
    n = int(labels.max()) + 1
    note = (
        f"random: kept {kept.shape[0]} of {n_shapes} shapes (margin {margin} x radius), "
        f"{n} clusters"
    )
    return NonGestureSet(kept, labels, tuple(f"{prefix}{c + 1}" for c in range(n)), (note,))
