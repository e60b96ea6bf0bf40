"""What a scored stream looked like, sample by sample: the spotter's outputs and every error.

The metrics of :mod:`spotting.evaluation.stream_metrics` say *how many* errors a stream had; a
:class:`StreamTrace` keeps *where*: both nets' outputs and the reported gesture per sample, and one
:class:`ErrorEvent` per substitution, insertion and deletion at the sample where the metrics count
it. It holds plain arrays (no viewer types), so a recorder can draw it (``teleop`` writes it to a
Rerun file) and a worker process can return it.

Where an error is counted:

- **substitution**: the first sample of the hold where the other gesture is reported
  (:attr:`~spotting.evaluation.events.HoldOutcome.reported_at`);
- **insertion**: the sample where the inserted report starts
  (:attr:`~spotting.evaluation.events.Insertion.index`);
- **deletion**: the hold's last sample, where it ends with nothing reported.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glove.io.recording import Recording
from spotting.errors import SpottingError
from spotting.evaluation.events import Outcome
from spotting.evaluation.stream_metrics import StreamMetrics
from spotting.spot import Spot
from spotting.spot_arrays import SpotArrays

__all__ = ["ErrorEvent", "ErrorKind", "StreamTrace", "error_events"]


class ErrorKind(enum.Enum):
    """The three errors of Table III's counts."""

    SUBSTITUTION = "substitution"
    INSERTION = "insertion"
    DELETION = "deletion"


@dataclass(frozen=True)
class ErrorEvent:
    """One error of a scored stream.

    Attributes:
        kind: substitution, insertion or deletion.
        index: the sample where the metrics count it (see the module docstring).
        gesture: the held gesture (substitution, deletion) or the inserted one (insertion).
        reported: the gesture reported instead (substitutions only).
        previous, next: the gestures of the holds around an insertion (``None`` at an end).
        hold: ``(start, stop)`` sample indices of the hold (substitutions, deletions).
    """

    kind: ErrorKind
    index: int
    gesture: str
    reported: str | None = None
    previous: str | None = None
    next: str | None = None
    hold: tuple[int, int] | None = None

    def describe(self) -> str:
        """One line, e.g. ``"insertion of G7 between G5 and G6"``."""
        if self.kind is ErrorKind.SUBSTITUTION:
            return f"substitution: {self.reported} reported while {self.gesture} was held"
        if self.kind is ErrorKind.DELETION:
            return f"deletion: {self.gesture} held, nothing reported"
        return (
            f"insertion of {self.gesture} between {self.previous or 'start'} "
            f"and {self.next or 'end'}"
        )


def error_events(metrics: StreamMetrics) -> list[ErrorEvent]:
    """Every error of ``metrics`` (one stream's), in sample order."""
    out: list[ErrorEvent] = []
    for h in metrics.holds:
        if h.outcome is Outcome.SUBSTITUTION:
            at = h.reported_at if h.reported_at is not None else h.start
            out.append(
                ErrorEvent(
                    ErrorKind.SUBSTITUTION,
                    at,
                    h.gesture,
                    reported=h.reported,
                    hold=(h.start, h.stop),
                )
            )
        elif h.outcome is Outcome.DELETION:
            out.append(
                ErrorEvent(ErrorKind.DELETION, h.stop - 1, h.gesture, hold=(h.start, h.stop))
            )
    for ins in metrics.insertions:
        out.append(
            ErrorEvent(
                ErrorKind.INSERTION, ins.index, ins.gesture, previous=ins.previous, next=ins.next
            )
        )
    out.sort(key=lambda e: e.index)
    return out


@dataclass(frozen=True, eq=False)
class StreamTrace:
    """A labelled test stream with the spotter's per-sample outputs and its errors.

    Attributes:
        recording: the stream (angles, button, ground-truth ``label`` and ``phase``).
        gesture_classes: net 1's classes, in output order.
        nongesture_classes: net 2's classes, in output order (empty without net 2).
        net1: (N, K1) net 1 outputs.
        net2: (N, K2) net 2 outputs, NaN on the samples where net 2 was not consulted.
        gesture: the reported gesture per sample (``None``: nothing).
        errors: every error, in sample order (:func:`error_events`).
    """

    recording: Recording
    gesture_classes: tuple[str, ...]
    nongesture_classes: tuple[str, ...]
    net1: np.ndarray
    net2: np.ndarray
    gesture: tuple[str | None, ...]
    errors: tuple[ErrorEvent, ...]

    @classmethod
    def of(
        cls,
        recording: Recording,
        spots: Sequence[Spot] | SpotArrays,
        metrics: StreamMetrics,
        *,
        gesture_classes: Sequence[str],
        nongesture_classes: Sequence[str] = (),
    ) -> StreamTrace:
        """The trace of ``spots`` (one per sample of ``recording``) scored as ``metrics``.

        ``spots`` is a list of :class:`Spot` (the push loop) or the :class:`SpotArrays` of a batch
        run that kept its net outputs (``Spotter.run(..., outputs=True)``).

        Raises:
            SpottingError: not one spot per sample, or arrays without net outputs.
        """
        n = len(recording)
        if len(spots) != n:
            raise SpottingError(
                f"StreamTrace: {len(spots)} spots for a recording of {n} samples "
                f"({recording.source!r})"
            )
        k1, k2 = len(gesture_classes), len(nongesture_classes)
        if isinstance(spots, SpotArrays):
            if spots.net1 is None:
                raise SpottingError(
                    "StreamTrace: the spot arrays hold no net outputs; run with outputs=True"
                )
            net1 = np.asarray(spots.net1, dtype=np.float64)
            net2 = (
                np.asarray(spots.net2, dtype=np.float64)
                if spots.net2 is not None and k2
                else np.full((n, k2), np.nan, dtype=np.float64)
            )
            gesture = tuple(spots.gestures())
        else:
            net1 = np.zeros((n, k1), dtype=np.float64)
            net2 = np.full((n, k2), np.nan, dtype=np.float64)
            for i, s in enumerate(spots):
                net1[i] = s.net1
                if s.net2 is not None and k2:
                    net2[i] = s.net2
            gesture = tuple(s.gesture for s in spots)
        return cls(
            recording=recording,
            gesture_classes=tuple(gesture_classes),
            nongesture_classes=tuple(nongesture_classes),
            net1=net1,
            net2=net2,
            gesture=gesture,
            errors=tuple(error_events(metrics)),
        )
