"""The records of stream scoring: how each hold came out, each insertion, each gesture's row."""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Outcome(enum.Enum):
    """How one held gesture was spotted."""

    CORRECT = "correct"
    SUBSTITUTION = "substitution"
    DELETION = "deletion"


@dataclass(frozen=True)
class HoldOutcome:
    """The outcome of one hold (one occurrence of a gesture).

    Attributes:
        gesture: the held gesture.
        start: index of the hold's first sample.
        stop: index one past the hold's last sample.
        outcome: correct, substitution or deletion.
        reported: the gesture reported instead (substitutions only), else ``None``.
        latency_ms: hold start → first correct decision [ms] (correct holds only), else ``None``.
        spurious_switches: reports starting inside the hold beyond the one expected.
        user: user id of the hold's first sample.
        approach_insertions: insertions in the stretch between the previous hold and this one.
        reported_at: sample index of the first report of ``reported`` in the hold (substitutions
            only, where the metrics count it), else ``None``.
    """

    gesture: str
    start: int
    stop: int
    outcome: Outcome
    reported: str | None = None
    latency_ms: float | None = None
    spurious_switches: int = 0
    user: int = 0
    approach_insertions: int = 0
    reported_at: int | None = None

    @property
    def trial_ok(self) -> bool:
        """Correct, with no insertion on the way to it (the stricter, paper-style trial)."""
        return self.outcome is Outcome.CORRECT and self.approach_insertions == 0


@dataclass(frozen=True)
class Insertion:
    """A report outside every hold that matches neither neighbouring hold.

    Attributes:
        gesture: the reported gesture.
        index: sample index where the report starts.
        t: sample time [s] of that index.
        previous: gesture of the previous hold (``None`` at the stream's start).
        next: gesture of the next hold (``None`` at the stream's end).
    """

    gesture: str
    index: int
    t: float
    previous: str | None
    next: str | None


@dataclass(frozen=True)
class GestureScore:
    """Counts of one gesture (one row of Table III).

    Attributes:
        occurrences: holds of the gesture.
        correct: correctly spotted holds.
        substitutions: holds where another gesture was reported instead.
        deletions: holds where nothing was reported.
        rr_pct: recognition rate, correct / occurrences [%] (NaN when it never occurs).
        latency_ms: mean latency of the correct holds [ms] (NaN when none).
        approach_insertions: insertions on the way to the gesture's holds.
        trial_rr_pct: holds correct with no insertion on the way / occurrences [%].
    """

    occurrences: int
    correct: int
    substitutions: int
    deletions: int
    rr_pct: float
    latency_ms: float
    approach_insertions: int = 0
    trial_rr_pct: float = float("nan")
