"""Buffered rows of one entity, sent to Rerun as columns (``send_columns``).

``rr.log`` costs about 100 µs a call; a column costs microseconds per row. So the recorder
appends each tick's values to a stream of its entity, and a stream sends its rows as one column
batch once it holds ``capacity`` of them (and on :meth:`Stream.flush`). A stream's kind and
width are fixed on first use: an entity that changes shape mid-recording is an error.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import TypeAlias, TypeVar

import numpy as np
import rerun as rr
from numpy.typing import NDArray

from teleop.frames import wxyz_to_xyzw
from teleop.recording.errors import RecorderError
from teleop.recording.timelines import SAMPLE, SIM_TIME

__all__ = [
    "BodyStream",
    "ScalarStream",
    "Send",
    "Stream",
    "StreamTable",
    "TextStream",
    "TransformStream",
    "check_time",
]

Columns: TypeAlias = rr.ComponentColumnList
"""What an archetype's ``columns()`` returns."""

Send: TypeAlias = Callable[[str, list[rr.TimeColumn], Columns], None]
"""Where a stream sends its rows: ``send(entity, time_columns, component_columns)``."""


def check_time(t: float, where: str) -> float:
    """``t`` as a float number of seconds.

    Raises:
        RecorderError: ``t`` is not a finite number, naming ``where``.
    """
    try:
        x = float(t)
    except (TypeError, ValueError):
        raise RecorderError(f"{where}: time must be a number of seconds, got {t!r}") from None
    if not math.isfinite(x):
        raise RecorderError(f"{where}: time must be finite, got {t!r}")
    return x


def time_indexes(t: Sequence[float], seq: Sequence[int] | None) -> list[rr.TimeColumn]:
    """The ``sim_time`` column (and the ``sample`` column when ``seq`` is given)."""
    idx = [rr.TimeColumn(SIM_TIME, duration=np.asarray(t, dtype=np.float64))]
    if seq is not None:
        idx.append(rr.TimeColumn(SAMPLE, sequence=np.asarray(seq, dtype=np.int64)))
    return idx


class Stream:
    """The buffered rows of one entity: times, optional sample indices, and (in subclasses) values.

    A subclass's ``append`` adds one row and sends the buffer once it holds ``capacity`` rows.
    """

    kind = "stream"

    def __init__(
        self, entity: str, send: Send, capacity: int, *, with_sample: bool = False
    ) -> None:
        self.entity = entity
        self.with_sample = with_sample
        self._send = send
        self._capacity = capacity
        self.t: list[float] = []
        self.seq: list[int] = []

    def __len__(self) -> int:
        return len(self.t)

    def describe(self) -> str:
        """The stream's kind in words, for the error when an entity changes shape."""
        return self.kind

    def flush(self) -> None:
        """Send the buffered rows, if any, and forget them."""
        if self.t:
            idx = time_indexes(self.t, self.seq if self.with_sample else None)
            self._send(self.entity, idx, self._columns())
            self._clear()

    def _time(self, t: float, seq: int | None) -> None:
        self.t.append(check_time(t, self.entity))
        if self.with_sample:
            if seq is None:  # pragma: no cover - the recorder always gives one
                raise RecorderError(f"entity {self.entity!r}: a sample index is required")
            self.seq.append(seq)

    def _row_added(self) -> None:
        if len(self.t) >= self._capacity:
            self.flush()

    def _columns(self) -> Columns:
        raise NotImplementedError

    def _clear(self) -> None:
        self.t.clear()
        self.seq.clear()


class ScalarStream(Stream):
    """Rows of ``width`` scalars (``rr.Scalars``)."""

    kind = "scalars"

    def __init__(
        self, entity: str, send: Send, capacity: int, width: int, *, with_sample: bool = False
    ) -> None:
        super().__init__(entity, send, capacity, with_sample=with_sample)
        self.width = width
        self.rows: list[NDArray[np.float64]] = []

    def describe(self) -> str:
        return f"scalars of {self.width} value(s)"

    def append(self, t: float, values: NDArray[np.float64], seq: int | None = None) -> None:
        """One row at ``t`` [s] (``values`` of ``width`` entries, not copied)."""
        self._time(t, seq)
        self.rows.append(values)
        self._row_added()

    def _columns(self) -> Columns:
        values = np.asarray(self.rows, dtype=np.float64).reshape(len(self.t), -1)
        return rr.Scalars.columns(scalars=values)

    def _clear(self) -> None:
        super()._clear()
        self.rows.clear()


class TextStream(Stream):
    """Rows of one text with its level (``rr.TextLog``)."""

    kind = "text"

    def __init__(self, entity: str, send: Send, capacity: int) -> None:
        super().__init__(entity, send, capacity)
        self.texts: list[str] = []
        self.levels: list[str] = []

    def append(self, t: float, text: str, level: str) -> None:
        """One text at ``t`` [s] with its Rerun level (``"INFO"``, ``"WARN"``, ``"DEBUG"``)."""
        self._time(t, None)
        self.texts.append(text)
        self.levels.append(level)
        self._row_added()

    def _columns(self) -> Columns:
        return rr.TextLog.columns(text=self.texts, level=self.levels)

    def _clear(self) -> None:
        super()._clear()
        self.texts.clear()
        self.levels.clear()


class TransformStream(Stream):
    """Rows of one pose (``rr.Transform3D``): translation [m] and quaternion (x, y, z, w)."""

    kind = "transform"

    def __init__(self, entity: str, send: Send, capacity: int) -> None:
        super().__init__(entity, send, capacity)
        self.translations: list[NDArray[np.float64]] = []
        self.quaternions: list[NDArray[np.float64]] = []

    def append(self, t: float, pos_m: NDArray[np.float64], quat_xyzw: NDArray[np.float64]) -> None:
        """One pose at ``t`` [s]."""
        self._time(t, None)
        self.translations.append(pos_m)
        self.quaternions.append(quat_xyzw)
        self._row_added()

    def _columns(self) -> Columns:
        return rr.Transform3D.columns(
            translation=np.asarray(self.translations, dtype=np.float64),
            quaternion=np.asarray(self.quaternions, dtype=np.float64),
        )

    def _clear(self) -> None:
        super()._clear()
        self.translations.clear()
        self.quaternions.clear()


_S = TypeVar("_S", bound=Stream)


class StreamTable:
    """The streams of a recording by entity, created on first use with a fixed kind and width."""

    def __init__(self, send: Send, capacity: int) -> None:
        self._send = send
        self._capacity = capacity
        self._streams: dict[str, Stream] = {}

    def __iter__(self) -> Iterator[Stream]:
        return iter(self._streams.values())

    def scalars(self, entity: str, width: int, *, with_sample: bool = False) -> ScalarStream:
        """The scalar stream of ``entity``, ``width`` values a row."""
        s = self._streams.get(entity)
        if isinstance(s, ScalarStream) and s.width == width and s.with_sample == with_sample:
            return s
        new = ScalarStream(entity, self._send, self._capacity, width, with_sample=with_sample)
        return self._register(new, s)

    def texts(self, entity: str) -> TextStream:
        """The text stream of ``entity``."""
        s = self._streams.get(entity)
        if isinstance(s, TextStream):
            return s
        return self._register(TextStream(entity, self._send, self._capacity), s)

    def transforms(self, entity: str) -> TransformStream:
        """The pose stream of ``entity``."""
        s = self._streams.get(entity)
        if isinstance(s, TransformStream):
            return s
        return self._register(TransformStream(entity, self._send, self._capacity), s)

    def _register(self, new: _S, old: Stream | None) -> _S:
        if old is not None:
            raise RecorderError(
                f"entity {new.entity!r}: logged as {old.describe()} before, now as {new.describe()}"
            )
        self._streams[new.entity] = new
        return new


class BodyStream:
    """The world poses of a model's moving bodies, one row of all of them per tick.

    Buffered as (T, B) arrays and sent as one ``Transform3D`` column batch per body, so a tick
    costs two array copies whatever the number of bodies.
    """

    def __init__(self, paths: Sequence[str], send: Send, capacity: int) -> None:
        self.paths = tuple(paths)
        self._send = send
        self._capacity = capacity
        self.t: list[float] = []
        self.pos: list[NDArray[np.float64]] = []
        self.quat_wxyz: list[NDArray[np.float64]] = []

    def append(self, t: float, pos_m: NDArray[np.float64], quat_wxyz: NDArray[np.float64]) -> None:
        """The (B, 3) positions [m] and (B, 4) quaternions (w, x, y, z) at ``t`` [s], not copied."""
        self.t.append(check_time(t, "world bodies"))
        self.pos.append(pos_m)
        self.quat_wxyz.append(quat_wxyz)
        if len(self.t) >= self._capacity:
            self.flush()

    def flush(self) -> None:
        """Send the buffered rows, if any, one batch per body, and forget them."""
        if not self.t:
            return
        idx = time_indexes(self.t, None)
        pos = np.stack(self.pos)  # (T, B, 3)
        quat = wxyz_to_xyzw(np.stack(self.quat_wxyz))  # (T, B, 4)
        for k, entity in enumerate(self.paths):
            columns = rr.Transform3D.columns(translation=pos[:, k], quaternion=quat[:, k])
            self._send(entity, idx, columns)
        self.t.clear()
        self.pos.clear()
        self.quat_wxyz.clear()
