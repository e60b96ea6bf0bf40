"""``GloveSource``: the interface of every glove stream (serial, replay, simulated)."""

from __future__ import annotations

import abc
from collections.abc import Iterator

from glove.errors import GloveError
from glove.sample import GloveSample


class SourceClosedError(GloveError):
    """A sample was asked of a source after ``close()``."""


class GloveSource(abc.ABC):
    """An iterator of :class:`GloveSample`, with ``close()`` and context-manager use.

    Subclasses implement :meth:`_next_sample` (return the next sample or raise ``StopIteration``) and,
    when they hold resources, :meth:`_close`. Timestamps are non-decreasing and come from the sample
    clock. ``period_s`` is the nominal sample period.
    """

    period_s: float = 0.015

    def __init__(self) -> None:
        self._closed = False

    @property
    def closed(self) -> bool:
        return self._closed

    def __iter__(self) -> Iterator[GloveSample]:
        return self

    def __next__(self) -> GloveSample:
        if self._closed:
            raise SourceClosedError(
                f"{type(self).__name__} is closed; open a new source to read again"
            )
        return self._next_sample()

    @abc.abstractmethod
    def _next_sample(self) -> GloveSample:
        """The next sample; raise ``StopIteration`` at the end of a finite stream."""

    def _close(self) -> None:  # noqa: B027 - optional hook, empty by default
        """Release resources (port, file). Called once."""

    def close(self) -> None:
        """Release the source. Idempotent."""
        if not self._closed:
            self._closed = True
            self._close()

    def __enter__(self) -> GloveSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
