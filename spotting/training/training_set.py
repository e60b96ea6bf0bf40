"""``TrainingSet``: the labelled feature patterns of a set of recordings, organised by runs.

A *run* is a maximal stretch of samples of one recording with the same phase and label. Runs of
``Phase.HOLD`` (or of an unknown phase with a label) of a class are its demonstrations; runs of
``TRANSITION`` or ``REST`` are the movements between gestures, the source of negatives and of mined
non-gestures. Each run knows the classes of the holds before and after it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from glove.io.recording import NO_LABEL, Phase, Recording
from spotting.errors import TrainingDataError
from spotting.features import FeatureExtractor


@dataclass(frozen=True)
class Run:
    """One run of equal (phase, label) samples.

    Attributes:
        recording: index of the recording in the list given.
        phase: the run's :class:`Phase`.
        label: the run's class name or ``None``.
        rows: indices of the feature rows (into ``TrainingSet.features``) in this run, in time
            order.
        prev_label: class of the nearest hold run before it in the same recording, or ``None``.
        next_label: class of the nearest hold run after it, or ``None``.
        gap: number of hold runs before this one in its recording; the movement runs between the
            same two holds (e.g. transition, rest, transition) share it and form one transition.
    """

    recording: int
    phase: Phase
    label: str | None
    rows: np.ndarray = field(repr=False)
    prev_label: str | None = None
    next_label: str | None = None
    gap: int = 0

    @property
    def is_hold(self) -> bool:
        return self.label is not None and self.phase in (Phase.HOLD, Phase.UNKNOWN)

    @property
    def is_movement(self) -> bool:
        return self.phase in (Phase.TRANSITION, Phase.REST)


@dataclass(frozen=True, eq=False)
class TrainingSet:
    """Features [x(t), x(t−n)] of every sample of the recordings that has an x(t−n) in its
    recording.

    Attributes:
        features: (M, 44) unscaled features.
        runs: the runs, in recording and time order.
        class_names: every class name met in the recordings (merged, first-seen order).
        n_lag: n of the features.
    """

    features: np.ndarray = field(repr=False)
    runs: tuple[Run, ...]
    class_names: tuple[str, ...]
    n_lag: int

    def hold_runs(self, label: str | None = None) -> list[Run]:
        return [r for r in self.runs if r.is_hold and (label is None or r.label == label)]

    def movement_runs(self) -> list[Run]:
        return [r for r in self.runs if r.is_movement]

    def transitions(self, a: str, b: str) -> list[np.ndarray]:
        """Feature rows of each whole movement from a hold of ``a`` to the next hold, of ``b``
        (all transition/rest runs between the two holds, joined in time order)."""
        groups: dict[tuple[int, int], list[np.ndarray]] = {}
        for r in self.movement_runs():
            if r.prev_label == a and r.next_label == b:
                groups.setdefault((r.recording, r.gap), []).append(r.rows)
        return [np.concatenate(v) for v in groups.values() if sum(x.size for x in v)]

    def movement_groups(self) -> list[int]:
        """For each of :meth:`movement_runs`, the index of the whole movement (between the same two
        holds of one recording) it belongs to."""
        keys: dict[tuple[int, int], int] = {}
        return [keys.setdefault((r.recording, r.gap), len(keys)) for r in self.movement_runs()]

    def movement_cores(self, edge: float) -> list[tuple[np.ndarray, int]]:
        """Rows of each movement run without the fraction ``edge`` of the whole movement next to a
        hold, with the index of that movement.

        The movement between two holds (transition, rest, transition) starts and ends at the
        gestures themselves; its samples next to a hold are still (or already) that gesture and
        must not be taught as negatives.
        """
        out: list[tuple[np.ndarray, int]] = []
        groups: dict[int, list[Run]] = {}
        for r, g in zip(self.movement_runs(), self.movement_groups(), strict=True):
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

    def movement_rows(self) -> np.ndarray:
        rows = [r.rows for r in self.movement_runs()]
        return np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)


def build_training_set(recordings: Sequence[Recording], n_lag: int) -> TrainingSet:
    """Form the features of every recording (the window restarts at each) and split them into
    runs."""
    recordings = list(recordings)
    if not recordings:
        raise TrainingDataError("no recordings given")
    extractor = FeatureExtractor(n_lag)
    names: list[str] = []
    feats: list[np.ndarray] = []
    runs: list[Run] = []
    offset = 0
    for ri, rec in enumerate(recordings):
        if not isinstance(rec, Recording):
            raise TrainingDataError(
                f"recording {ri}: expected a glove.Recording, got {type(rec).__name__}"
            )
        names += [c for c in rec.class_names if c not in names]
        f, index = extractor.batch(rec.angles)
        feats.append(f)
        if len(rec) == 0:
            continue
        # Recording fills these in __post_init__; asarray only narrows their Optional type.
        label = np.asarray(rec.label).astype(np.int64)
        phase = np.asarray(rec.phase).astype(np.int64)
        change = np.flatnonzero((np.diff(label) != 0) | (np.diff(phase) != 0)) + 1
        bounds = np.concatenate([[0], change, [len(rec)]])
        rec_runs: list[tuple[Phase, str | None, np.ndarray]] = []
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            lo, hi = np.searchsorted(index, [a, b])
            lab = None if label[a] == NO_LABEL else rec.class_names[label[a]]
            rec_runs.append((Phase(int(phase[a])), lab, np.arange(lo, hi, dtype=np.int64) + offset))
        holds = [
            (i, lab)
            for i, (ph, lab, _) in enumerate(rec_runs)
            if lab is not None and ph in (Phase.HOLD, Phase.UNKNOWN)
        ]
        for i, (ph, lab, rows) in enumerate(rec_runs):
            prev = [h for j, h in holds if j < i]
            nxt = [h for j, h in holds if j > i]
            runs.append(
                Run(
                    ri,
                    ph,
                    lab,
                    rows,
                    prev[-1] if prev else None,
                    nxt[0] if nxt else None,
                    len(prev),
                )
            )
        offset += f.shape[0]
    features = np.concatenate(feats) if feats else np.zeros((0, 44))
    return TrainingSet(features, tuple(runs), tuple(names), extractor.n_lag)


def spaced(rows: np.ndarray, count: int) -> np.ndarray:
    """``count`` evenly spaced entries of ``rows`` (centred in equal parts); all when ``count`` is
    -1 or not smaller than the run; none when 0."""
    n = rows.shape[0]
    if count < 0 or count >= n:
        return rows
    if count == 0:
        return rows[:0]
    pos = ((np.arange(count) + 0.5) * n / count).astype(np.int64)
    return rows[np.minimum(pos, n - 1)]
