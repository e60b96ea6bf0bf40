"""``ReplaySource``: a recording file (or an in-memory :class:`Recording`) played back as a glove
stream."""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable

from glove.errors import GloveValueError
from glove.io.recording import NO_LABEL, Phase, Recording, load_recording
from glove.sample import GloveSample
from glove.source import GloveSource

logger = logging.getLogger(__name__)


class ReplaySource(GloveSource):
    """Yields a recording's samples in order, with their recorded timestamps.

    Args:
        path_or_recording: a recording file (``.npz``, or ``.csv`` via :mod:`glove.io.csv_io`) or a
            :class:`Recording`.
        speed: ``None`` yields as fast as possible; ``1.0`` paces the samples in real time by their
            timestamps; ``k`` plays ``k`` times faster (``0.5`` at half speed). Must be positive.
        clock: monotonic clock [s] used for pacing (tests pass a fake one).
        sleep: sleep function used for pacing.

    Attributes:
        recording: the recording being played; read ground truth from it with :attr:`index`.
        index: index of the sample most recently returned (``-1`` before the first).
    """

    def __init__(
        self,
        path_or_recording: Recording | str | os.PathLike,
        speed: float | None = None,
        *,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        super().__init__()
        if speed is not None:
            try:
                speed = float(speed)
            except (TypeError, ValueError):
                raise GloveValueError(
                    f"replay speed must be a positive number or None, got {speed!r}"
                ) from None
            if not math.isfinite(speed) or speed <= 0:
                raise GloveValueError(
                    f"replay speed must be a positive finite number or None, got {speed!r}"
                )
        if isinstance(path_or_recording, Recording):
            self.recording = path_or_recording
        else:
            self.recording = _load_any(path_or_recording)
        self.speed = speed
        self.period_s = self.recording.period_s
        self.index = -1
        self._clock = clock
        self._sleep = sleep
        self._t0_wall: float | None = None

    def __len__(self) -> int:
        return len(self.recording)

    @property
    def label(self) -> str | None:
        """Ground-truth class name of the current sample (``None`` for none or before the first)."""
        if self.index < 0 or int(self.recording.label[self.index]) == NO_LABEL:
            return None
        return self.recording.label_of(self.index)

    @property
    def phase(self) -> Phase:
        """Ground-truth phase of the current sample (UNKNOWN before the first)."""
        return Phase.UNKNOWN if self.index < 0 else Phase(int(self.recording.phase[self.index]))

    def _next_sample(self) -> GloveSample:
        i = self.index + 1
        rec = self.recording
        if i >= len(rec):
            raise StopIteration
        if self.speed is not None:
            now = self._clock()
            if self._t0_wall is None:
                self._t0_wall = now
            due = self._t0_wall + (float(rec.t[i]) - float(rec.t[0])) / self.speed
            if due > now:
                self._sleep(due - now)
        self.index = i
        return GloveSample(float(rec.t[i]), rec.angles[i], bool(rec.button[i]))


def _load_any(path: str | os.PathLike) -> Recording:
    """A recording from ``.npz`` or ``.csv`` (by suffix)."""
    if str(path).lower().endswith(".csv"):
        from glove.io.csv_io import load_csv

        return load_csv(path)
    return load_recording(path)
