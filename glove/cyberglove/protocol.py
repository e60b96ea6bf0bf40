"""The CyberGlove II serial protocol: byte encoders and a pure, incremental record parser.

Link: 115200 baud, 8N1. Commands (host → glove):

* ``G``: poll one record; reply ``G`` + 22 sensor bytes (+ status byte) + ``0x00``.
* ``S``: stream records at the sample period, each ``S`` + 22 sensor bytes (+ status byte) +
  ``0x00``, until the host sends ``0x03``.
* ``t w1 w2\\r``: set the period to ``w1 * w2 / 115200`` s (15 ms is ``t 1728 1\\r``).
* ``u 1\\r`` / ``u 0\\r``: include / omit the status byte (bit 0 glove plugged in, bit 1 wrist
  button).

Sensor bytes are 1–255: ``0x00`` only ever ends a record. Errors arrive as ``e`` + a code: ``e?``
unknown command, ``eg`` glove not plugged in, ``es`` sampling too fast.

:class:`RecordParser` turns arbitrary chunks of received bytes into :class:`RawRecord` and
:class:`ErrorReply` events. It frames records by their fixed length and checks that no sensor byte
is 0 and that the terminator is; a candidate that fails is a torn record or garbage: its header byte
is dropped and the scan resumes at the very next byte, so a real record hidden inside a torn one is
found.

Counting (cumulative attributes):

* ``dropped_bytes``: every byte that is not part of an emitted record or error reply (garbage, torn
  records). Bytes + emitted records' bytes + error replies' bytes + :attr:`~RecordParser.pending`
  always equal the bytes fed.
* ``dropped_records``: gaps between emitted records in which at least one record candidate (a header
  byte) failed — a torn record counts once; garbage without a header byte counts zero. Each emitted
  record carries ``lost_before`` (0 or 1) so a driver can keep its sample clock on the device's
  count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from glove.errors import GloveValueError
from glove.layout import N_SENSORS

BAUDRATE = 115200
STOP = b"\x03"
POLL = b"G"
STREAM = b"S"
TERMINATOR = 0x00
STATUS_PLUGGED = 0x01
"""Status bit 0: the glove is plugged in to its interface."""
STATUS_BUTTON = 0x02
"""Status bit 1: the wrist button is pressed."""

ERROR_CODES: dict[str, str] = {
    "?": "unknown command",
    "g": "glove not plugged in",
    "s": "sampling too fast",
}
"""Error reply codes (``e`` + code) and their meaning."""

_HEADERS = b"SG"
_E = ord("e")
_ERROR_CODE_BYTES = frozenset(ord(c) for c in ERROR_CODES)


def record_length(status_byte: bool, n_sensors: int = N_SENSORS) -> int:
    """Bytes in one record: header + sensors (+ status) + terminator."""
    return 1 + n_sensors + (1 if status_byte else 0) + 1


def min_period_s(
    status_byte: bool = True, n_sensors: int = N_SENSORS, baudrate: int = BAUDRATE
) -> float:
    """The shortest period the link can carry: one record's bits (10 per byte at 8N1) per period."""
    return record_length(status_byte, n_sensors) * 10 / baudrate


def period_words(period_s: float, baudrate: int = BAUDRATE) -> tuple[int, int]:
    """``(w1, w2)`` for ``t w1 w2\\r`` such that ``w1 * w2 / baudrate`` is nearest ``period_s``.

    Raises:
        GloveValueError: ``period_s`` not positive and finite, or too long for two 16-bit words.
    """
    try:
        period_s = float(period_s)
    except (TypeError, ValueError):
        raise GloveValueError(
            f"period_s must be a positive number of seconds, got {period_s!r}"
        ) from None
    if not np.isfinite(period_s) or period_s <= 0:
        raise GloveValueError(f"period_s must be a positive number of seconds, got {period_s!r}")
    ticks = max(1, round(period_s * baudrate))
    w2 = 1
    while ticks // w2 > 65535:
        w2 += 1
        if w2 > 65535:
            raise GloveValueError(
                f"period_s={period_s} s is too long for the glove's period command"
            )
    return max(1, round(ticks / w2)), w2


def period_command(period_s: float) -> bytes:
    """The ``t w1 w2\\r`` command for ``period_s``."""
    w1, w2 = period_words(period_s)
    return f"t {w1} {w2}\r".encode("ascii")


def status_command(enabled: bool) -> bytes:
    """The ``u 1\\r`` / ``u 0\\r`` command."""
    return b"u 1\r" if enabled else b"u 0\r"


def encode_record(
    raw: np.ndarray | bytes, status: int | None = None, kind: bytes = STREAM
) -> bytes:
    """One record as the glove sends it.

    Args:
        raw: 22 sensor values, each 1–255.
        status: the status byte, or ``None`` when the status byte is disabled.
        kind: ``b"S"`` (streamed) or ``b"G"`` (poll reply).
    """
    arr = np.asarray(list(raw) if isinstance(raw, (bytes, bytearray)) else raw)
    if arr.shape != (N_SENSORS,):
        raise GloveValueError(f"a record needs {N_SENSORS} sensor bytes, got shape {arr.shape}")
    bad = (arr < 1) | (arr > 255)
    if np.any(bad):
        j = int(np.flatnonzero(bad)[0])
        raise GloveValueError(
            f"sensor byte {j} is {arr[j]}; sensor bytes are 1-255 (0 ends a record)"
        )
    body = arr.astype(np.uint8).tobytes()
    if kind not in (STREAM, POLL):
        raise GloveValueError(f"record kind must be b'S' or b'G', got {kind!r}")
    tail = b"" if status is None else bytes([int(status) & 0xFF])
    return kind + body + tail + b"\x00"


@dataclass(frozen=True)
class RawRecord:
    """One parsed record.

    Attributes:
        kind: ``"S"`` (streamed) or ``"G"`` (poll reply).
        raw: the 22 sensor bytes.
        status: the status byte, or ``None`` when it is disabled.
        lost_before: 1 when a torn or invalid record was dropped since the previous record, else 0.
    """

    kind: str
    raw: bytes
    status: int | None = None
    lost_before: int = 0

    @property
    def button(self) -> bool:
        return bool(self.status is not None and self.status & STATUS_BUTTON)

    @property
    def plugged(self) -> bool:
        """Whether the status byte says the glove is plugged in (``True`` without a status byte)."""
        return self.status is None or bool(self.status & STATUS_PLUGGED)

    def raw_array(self) -> np.ndarray:
        return np.frombuffer(self.raw, dtype=np.uint8).copy()


@dataclass(frozen=True)
class ErrorReply:
    """An ``e`` + code reply from the glove."""

    code: str

    @property
    def meaning(self) -> str:
        return ERROR_CODES.get(self.code, "unknown error")


class RecordParser:
    """Incremental parser: bytes in (any chunking), records and error replies out.

    Args:
        status_byte: whether records carry the status byte (``u 1``).
        n_sensors: sensor bytes per record (22 for a CyberGlove II).
    """

    def __init__(self, status_byte: bool = True, n_sensors: int = N_SENSORS) -> None:
        self.status_byte = bool(status_byte)
        self.n_sensors = int(n_sensors)
        self.record_length = record_length(self.status_byte, self.n_sensors)
        self.dropped_bytes = 0
        self.dropped_records = 0
        self.records = 0
        self.errors = 0
        self.bytes_fed = 0
        self._buf = bytearray()
        self._gap_failed = False
        # Bytes up to this offset in _buf were examined by a failed record candidate; an 'e' there
        # is a sensor value of a torn record, not an error reply.
        self._tainted = 0

    @property
    def pending(self) -> int:
        """Bytes held back waiting for the rest of a record or error reply."""
        return len(self._buf)

    def feed(self, data: bytes) -> list[RawRecord | ErrorReply]:
        """Parse ``data`` (appended to any pending bytes); return the complete events, in order."""
        self.bytes_fed += len(data)
        buf = self._buf
        buf += data
        out: list[RawRecord | ErrorReply] = []
        n = len(buf)
        i = 0
        reclen = self.record_length
        nsens = self.n_sensors
        while i < n:
            b = buf[i]
            if b in _HEADERS:
                end = i + reclen
                body = buf[i + 1 : min(end, n)][:nsens]
                if (
                    TERMINATOR in body
                ):  # a zero where a sensor byte must be: torn record, fail early
                    self._fail(i, end)
                    i += 1
                    continue
                if end > n:
                    break  # wait for the rest
                if buf[end - 1] == TERMINATOR:
                    status = buf[i + 1 + nsens] if self.status_byte else None
                    out.append(RawRecord(chr(b), bytes(body), status, 1 if self._gap_failed else 0))
                    if self._gap_failed:
                        self.dropped_records += 1
                        self._gap_failed = False
                    self.records += 1
                    i = end
                    continue
                self._fail(i, end)
                i += 1
                continue
            if b == _E and i >= self._tainted:
                if i + 1 >= n:
                    break
                if buf[i + 1] in _ERROR_CODE_BYTES:
                    out.append(ErrorReply(chr(buf[i + 1])))
                    self.errors += 1
                    i += 2
                    continue
            self.dropped_bytes += 1
            i += 1
        del buf[:i]
        self._tainted = max(0, self._tainted - i)
        return out

    def _fail(self, i: int, end: int) -> None:
        self.dropped_bytes += 1
        self._gap_failed = True
        self._tainted = max(self._tainted, end)

    def finish(self) -> None:
        """End of input: pending bytes are dropped (a record torn at the end counts as dropped)."""
        if self._buf:
            if self._buf[0] in _HEADERS:
                self._gap_failed = True
            self.dropped_bytes += len(self._buf)
            self._buf.clear()
        self._tainted = 0
        if self._gap_failed:
            self.dropped_records += 1
            self._gap_failed = False
