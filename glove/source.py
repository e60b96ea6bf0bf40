"""What a glove stream is: ``GloveStream``, the contract a consumer relies on, and ``GloveSource``,
the base class every stream of this package (serial, replay, simulated) is built on."""

from __future__ import annotations

import abc
from collections.abc import Iterator
from typing import Protocol, runtime_checkable

from glove.errors import GloveError
from glove.sample import GloveSample


class SourceClosedError(GloveError):
    """A sample was asked of a source after ``close()``."""


@runtime_checkable
class GloveStream(Protocol):
    """What a consumer (the session, a spotter's runner, a recorder) may rely on of a source.

    Iterating yields :class:`GloveSample` objects with non-decreasing ``t`` from the sample clock;
    a finite stream ends with ``StopIteration``. ``period_s`` is the nominal sample period [s].
    ``close()`` releases the source and is idempotent; a ``with`` block closes it on exit. Any
    object with these members is a glove source; :class:`GloveSource` is the usual way to build one.
    """

    period_s: float

    def __iter__(self) -> Iterator[GloveSample]: ...

    def __next__(self) -> GloveSample: ...

    def close(self) -> None: ...

    def __enter__(self) -> GloveStream: ...

    def __exit__(self, *exc: object) -> None: ...


class GloveSource(abc.ABC):
    """An iterator of :class:`GloveSample`, with ``close()`` and context-manager use.

    Subclasses implement :meth:`_next_sample` (return the next sample or raise ``StopIteration``)
    and, when they hold resources, :meth:`_close`. Timestamps are non-decreasing and come from the
    sample clock. ``period_s`` is the nominal sample period.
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

    @property
    def label(self) -> str | None:
        """Ground truth: the class of the sample returned last (``None``: none, or unknown, as for
        a real glove). Sources that know it (replay, the simulated glove) override this."""
        return None

    @property
    def phase(self):  # -> glove.io.recording.Phase (imported here only when asked)
        """Ground truth: the phase of the sample returned last (``Phase.UNKNOWN`` when unknown)."""
        from glove.io.recording import Phase

        return Phase.UNKNOWN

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
