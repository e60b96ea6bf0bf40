"""``SpotArrays``: the spotter's decisions for a whole recording, one array per field.

What :meth:`Spotter.run <spotting.spotter.Spotter.run>` returns. A list of
:class:`~spotting.spot.Spot` objects costs ~590 B per sample (190 MB on Test 4's 320 882
samples); these arrays cost 15 B per sample without the net outputs. Indexing or iterating gives
:class:`Spot` objects for callers that want them; :meth:`SpotArrays.gestures` gives the per-sample
names for scoring.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from spotting.errors import SpottingError
from spotting.spot import Spot, Stage

NONE = -1
"""The class index of "nothing" in :attr:`SpotArrays.gesture` and :attr:`SpotArrays.candidate`."""

REJECT_OK, REJECT_NET1, REJECT_NET2, REJECT_FILTER, REJECT_MOTION = 0, 1, 2, 3, 4
"""Codes of :attr:`SpotArrays.rejected`: not held back, then :class:`Stage` NET1, NET2, FILTER,
MOTION (the stillness gate)."""

STAGES: tuple[Stage | None, ...] = (None, Stage.NET1, Stage.NET2, Stage.FILTER, Stage.MOTION)
"""Code → :class:`Stage` (``None`` for :data:`REJECT_OK`)."""


@dataclass(frozen=True, eq=False)
class SpotArrays:
    """Per-sample decisions of a spotter over one recording (the fields of :class:`Spot` as arrays).

    Attributes:
        t: (N,) sample times [s].
        gesture: (N,) reported class index into ``gesture_classes`` after the filter, or
            :data:`NONE`.
        fresh: (N,) the first sample of a newly reported gesture (where a command is issued).
        candidate: (N,) net 1's accepted class index, or :data:`NONE`.
        rejected: (N,) which stage held the sample back (:data:`REJECT_OK` … :data:`REJECT_MOTION`).
        net2_used: (N,) whether net 2 was consulted (net 1 accepted the pattern).
        net1: (N, K1) net 1 outputs (zeros while the feature window fills), or ``None`` when the run
            kept no outputs.
        net2: (N, K2) net 2 outputs (NaN where it was not consulted), or ``None`` (no net 2, or no
            outputs kept).
        gesture_classes: the class names the indices refer to.
    """

    t: np.ndarray
    gesture: np.ndarray
    fresh: np.ndarray
    candidate: np.ndarray
    rejected: np.ndarray
    net2_used: np.ndarray
    net1: np.ndarray | None = field(repr=False)
    net2: np.ndarray | None = field(repr=False)
    gesture_classes: tuple[str, ...]

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        for name in ("gesture", "fresh", "candidate", "rejected", "net2_used", "net1", "net2"):
            v = getattr(self, name)
            if v is not None and v.shape[0] != n:
                raise SpottingError(
                    f"SpotArrays: {name} has {v.shape[0]} rows but there are {n} samples"
                )

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def _name(self, k: int) -> str | None:
        return None if k == NONE else self.gesture_classes[k]

    def gestures(self) -> list[str | None]:
        """The reported gesture name (or ``None``) per sample."""
        names = np.array([*self.gesture_classes, None], dtype=object)
        return names[self.gesture].tolist()  # index -1 is the trailing None

    def fresh_indices(self) -> np.ndarray:
        """Indices of the samples where a newly reported gesture starts (a command is issued)."""
        return np.flatnonzero(self.fresh)

    def spot(self, i: int) -> Spot:
        """Sample ``i`` as a :class:`Spot` (net outputs zero-sized when the run kept none)."""
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"SpotArrays: sample {i} out of range for {n} samples")
        i %= n
        net1 = self.net1[i].copy() if self.net1 is not None else np.zeros(0)
        net2 = self.net2[i].copy() if self.net2 is not None and bool(self.net2_used[i]) else None
        return Spot(
            float(self.t[i]),
            self._name(int(self.gesture[i])),
            bool(self.fresh[i]),
            self._name(int(self.candidate[i])),
            net1,
            net2,
            STAGES[int(self.rejected[i])],
        )

    def __getitem__(self, i: int) -> Spot:
        return self.spot(i)

    def __iter__(self) -> Iterator[Spot]:
        return (self.spot(i) for i in range(len(self)))

    def spots(self) -> list[Spot]:
        """Every sample as a :class:`Spot` (for callers that need the objects)."""
        return list(self)

    def same_decisions(self, other: SpotArrays) -> bool:
        """Whether every decision field (not the net outputs) is equal."""
        return (
            self.gesture_classes == other.gesture_classes
            and np.array_equal(self.t, other.t)
            and np.array_equal(self.gesture, other.gesture)
            and np.array_equal(self.fresh, other.fresh)
            and np.array_equal(self.candidate, other.candidate)
            and np.array_equal(self.rejected, other.rejected)
            and np.array_equal(self.net2_used, other.net2_used)
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SpotArrays):
            return NotImplemented
        return (
            self.same_decisions(other)
            and _same(self.net1, other.net1)
            and _same(self.net2, other.net2)
        )

    __hash__ = None  # type: ignore[assignment]


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return np.array_equal(a, b, equal_nan=True)
