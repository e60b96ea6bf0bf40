"""Static metrics: one prediction per snapshot against its true class.

:func:`static_metrics` scores one prediction per snapshot: accuracy, a confusion matrix (with a
"rejected" column for ``None`` predictions), and, for open-set data, the recognised rate of gesture
samples and the false-accept rate of non-gesture samples.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from spotting.errors import TrainingDataError


@dataclass(frozen=True, eq=False)
class StaticMetrics:
    """Metrics of one prediction per snapshot.

    Attributes:
        classes: the class names, in confusion-matrix order. confusion: (K, K + 1) counts; row =
        true class, column = predicted class, last column = rejected
            (prediction ``None``).
        n: samples scored. accuracy_pct: predictions equal to the truth / samples [%] (samples whose
        truth is ``None`` count as
            correct only when rejected).
        recognised_pct: gesture samples (truth a class not in ``nongesture_classes``) predicted
        exactly [%]. false_accept_pct: non-gesture samples (truth in ``nongesture_classes`` or
        ``None``) predicted as a
            gesture class [%] (NaN when there are none).
        rejected_pct: gesture samples predicted ``None`` [%].
        per_class_pct: accuracy per true class [%].
        nongesture_classes: the classes treated as non-gestures.
    """

    classes: tuple[str, ...]
    confusion: np.ndarray
    n: int
    accuracy_pct: float
    recognised_pct: float
    false_accept_pct: float
    rejected_pct: float
    per_class_pct: dict[str, float]
    nongesture_classes: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {
            "accuracy": self.accuracy_pct,
            "recognised": self.recognised_pct,
            "false_accept": self.false_accept_pct,
            "rejected": self.rejected_pct,
            "n": self.n,
            "classes": list(self.classes),
            "per_class": dict(self.per_class_pct),
            "confusion": self.confusion.tolist(),
        }


def _names(values: Iterable, what: str) -> list[str | None]:
    out: list[str | None] = []
    for v in values:
        if v is None:
            out.append(None)
        elif isinstance(v, float) and not np.isfinite(v):
            raise TrainingDataError(f"static_metrics: {what} holds a non-finite value {v!r}")
        else:
            out.append(str(v.item() if isinstance(v, np.generic) else v))
    return out


def static_metrics(
    y_true: Iterable,
    y_pred: Iterable,
    *,
    classes: Sequence | None = None,
    nongesture_classes: Iterable = (),
) -> StaticMetrics:
    """Accuracy, confusion matrix and open-set rates of snapshot predictions.

    Args:
        y_true: true class per sample (names or numbers; compared as strings); ``None`` = no class.
        y_pred: predicted class per sample; ``None`` = rejected (nothing spotted). classes: class
        order of the confusion matrix (default: sorted true and predicted classes).
        nongesture_classes: true classes that are non-gestures (open set): their samples should be
        rejected
            or predicted as a non-gesture class, and count towards the false-accept rate.

    Raises:
        TrainingDataError: on different lengths, no samples, or a class missing from ``classes``.
    """
    yt = _names(y_true, "y_true")
    yp = _names(y_pred, "y_pred")
    if len(yt) != len(yp):
        raise TrainingDataError(
            f"static_metrics: y_true has {len(yt)} entries but y_pred has {len(yp)}"
        )
    if not yt:
        raise TrainingDataError("static_metrics: no samples to score")
    nong = tuple(
        dict.fromkeys(c for c in _names(nongesture_classes, "nongesture_classes") if c is not None)
    )
    if classes is None:
        present = {c for c in yt + yp if c is not None} | set(nong)
        cls = tuple(sorted(present, key=_natural_key))
    else:
        cls = tuple(dict.fromkeys(c for c in _names(classes, "classes") if c is not None))
        unknown = sorted({c for c in yt + yp if c is not None and c not in cls}, key=_natural_key)
        if unknown:
            raise TrainingDataError(
                f"static_metrics: class(es) {', '.join(unknown)} not in classes ({', '.join(cls)})"
            )
    index = {c: i for i, c in enumerate(cls)}
    k = len(cls)
    ti = np.array([k if c is None else index[c] for c in yt], dtype=np.int64)  # k: no true class
    pi = np.array([k if c is None else index[c] for c in yp], dtype=np.int64)  # k: rejected
    conf = np.zeros((k + 1, k + 1), dtype=np.int64)
    np.add.at(conf, (ti, pi), 1)
    confusion = conf[:k, :]
    n = len(yt)
    accuracy = 100.0 * float(np.count_nonzero(ti == pi)) / n
    ng_idx = np.array([index[c] for c in nong if c in index], dtype=np.int64)
    is_ng_true = np.isin(ti, ng_idx) | (ti == k)
    is_gesture_pred = (pi != k) & ~np.isin(pi, ng_idx)
    gest = ~is_ng_true
    recognised = (
        100.0 * float(np.count_nonzero(gest & (ti == pi))) / gest.sum()
        if gest.any()
        else float("nan")
    )
    rejected = (
        100.0 * float(np.count_nonzero(gest & (pi == k))) / gest.sum()
        if gest.any()
        else float("nan")
    )
    false_accept = (
        100.0 * float(np.count_nonzero(is_ng_true & is_gesture_pred)) / is_ng_true.sum()
        if is_ng_true.any()
        else float("nan")
    )
    per_class = {}
    for c, i in index.items():
        row = confusion[i]
        per_class[c] = 100.0 * float(row[i]) / float(row.sum()) if row.sum() else float("nan")
    confusion.setflags(write=False)
    return StaticMetrics(
        classes=cls,
        confusion=confusion,
        n=n,
        accuracy_pct=accuracy,
        recognised_pct=recognised,
        false_accept_pct=false_accept,
        rejected_pct=rejected,
        per_class_pct=per_class,
        nongesture_classes=nong,
    )


def _natural_key(name: str) -> tuple:
    """Sort "G2" before "G10" and "2" before "10"."""
    digits = "".join(ch for ch in name if ch.isdigit())
    prefix = "".join(ch for ch in name if not ch.isdigit())
    return (prefix, int(digits) if digits else -1, name)
