"""``Spot``: the spotter's decision for one glove sample, and :class:`Stage`, which stage held it
back."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class Stage(enum.StrEnum):
    """A stage of the spotter that can turn a sample's decision into "nothing" or hold it back.

    A ``StrEnum``: each member equals its word (``Stage.NET2 == "net2"``), which is what recordings
    and reports write.
    """

    NET1 = "net1"
    """No output of net 1 passed the accept threshold (or the feature window is still filling)."""
    NET2 = "net2"
    """Net 2 recognised a non-gesture."""
    MOTION = "motion"
    """Net 1 accepted a gesture but the hand was moving (:mod:`spotting.stillness`)."""
    FILTER = "filter"
    """The nets accepted a gesture but the minimum-active filter reports something else."""


@dataclass(frozen=True, eq=False)
class Spot:
    """One decision of :class:`spotting.spotter.Spotter`, one per glove sample.

    Attributes:
        t: the sample's time [s] (sample clock).
        gesture: the reported gesture after both nets and the minimum-active filter, or ``None``.
        fresh: ``True`` on the first sample of a newly reported gesture (a change from ``None`` or
            from another gesture); this is where a command is issued.
        candidate: net 1's accepted class (highest output at or above the accept threshold) before
            net 2 and the filter; ``None`` when net 1 accepted nothing or features are not ready
            yet.
        net1: (K1,) net 1 outputs in ``Spotter.gesture_classes`` order; all zeros while the feature
            window fills (the first ``n_lag`` samples after a reset).
        net2: (K2,) net 2 outputs in ``Spotter.nongesture_classes`` order, or ``None`` when there is
            no net 2 or it was not consulted (net 1 accepted nothing).
        rejected_by: the :class:`Stage` that turned this sample's decision into "nothing" or held
            it back (``FILTER``: the nets accepted ``candidate``, the filter waits for it to be
            active long enough), or ``None``.
    """

    t: float
    gesture: str | None
    fresh: bool
    candidate: str | None
    net1: np.ndarray = field(repr=False)
    net2: np.ndarray | None = field(default=None, repr=False)
    rejected_by: Stage | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Spot):
            return NotImplemented
        return (
            self.t == other.t
            and self.gesture == other.gesture
            and self.fresh == other.fresh
            and self.candidate == other.candidate
            and self.rejected_by == other.rejected_by
            and np.array_equal(self.net1, other.net1)
            and (
                (self.net2 is None and other.net2 is None)
                or (
                    self.net2 is not None
                    and other.net2 is not None
                    and np.array_equal(self.net2, other.net2)
                )
            )
        )

    __hash__ = None  # type: ignore[assignment]
