"""The operator's intended gestures as ground truth: the session's spotting scored against them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glove.io.recording import Recording
from spotting.evaluation import StreamMetrics, stream_metrics

__all__ = ["SpottingScore", "decisions_per_sample", "score_spotting"]


def decisions_per_sample(
    t_s: np.ndarray, spots: Sequence[tuple[float, str | None]]
) -> list[str | None]:
    """Per-sample reported gestures from the session's changes ``(session time, gesture)``.

    ``t_s`` are the samples' session times (the first sample at 0); each sample gets the last change
    at or before it.
    """
    if not spots:
        return [None] * len(t_s)
    times = np.array([t for t, _ in spots], dtype=np.float64)
    names = [g for _, g in spots]
    idx = np.searchsorted(times, np.asarray(t_s, dtype=np.float64) + 1e-9, side="right") - 1
    return [names[i] if i >= 0 else None for i in idx.tolist()]


@dataclass(frozen=True, eq=False)
class SpottingScore:
    """How the session's spotting did against what the operator meant.

    Attributes:
        intended: holds of a gesture the operator made (each one occurrence).
        reported: gestures the spotter reported (a change to a gesture).
        correct, substitutions, deletions: outcomes of the intended holds.
        insertions: reports outside every hold that match neither neighbouring hold.
        metrics: the full :class:`~spotting.evaluation.stream_metrics.StreamMetrics`.
    """

    intended: int
    reported: int
    correct: int
    substitutions: int
    deletions: int
    insertions: int
    metrics: StreamMetrics

    def to_dict(self) -> dict:
        return {
            "intended_gestures": self.intended,
            "reported_gestures": self.reported,
            "correct": self.correct,
            "substitutions": self.substitutions,
            "insertions": self.insertions,
            "deletions": self.deletions,
            "substitution_pairs": {
                f"{a}->{b}": n for (a, b), n in sorted(self.metrics.substitution_pairs().items())
            },
            "insertion_gestures": sorted(i.gesture for i in self.metrics.insertions),
        }


def score_spotting(
    truth: Recording, spots: Sequence[tuple[float, str | None]], gestures: Sequence[str]
) -> SpottingScore:
    """Score a session's reported gestures against the operator's glove ground truth.

    Args:
        truth: the operator's glove stream with labels and phases (sample times from 0).
        spots: :attr:`teleop.session.SessionResult.spots`.
        gestures: the spotter's gesture classes (the ones scored).
    """
    decisions = decisions_per_sample(truth.t - (truth.t[0] if len(truth) else 0.0), spots)
    m = stream_metrics(truth, decisions, gestures=gestures)
    prev = None
    reported = 0
    for g in decisions:
        if g is not None and g != prev:
            reported += 1
        prev = g
    return SpottingScore(
        intended=m.occurrences,
        reported=reported,
        correct=m.correct,
        substitutions=m.substitutions,
        deletions=m.deletions,
        insertions=m.n_insertions,
        metrics=m,
    )
