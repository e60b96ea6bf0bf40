"""``RecordingWriter``: write a long recording in chunks, so an interrupted run keeps what it had.

While recording to ``rec.npz`` the writer keeps a side folder ``rec.npz.partial/`` holding
``header.json`` (the recording's header) and one ``chunk-NNNNNN.npz`` per ``chunk_samples`` samples,
each written atomically (temp file + rename). :meth:`RecordingWriter.close` joins the chunks into
the final ``rec.npz`` (atomically, :meth:`Recording.save`) and removes the folder.

If the process dies before ``close`` (power cut, ``kill -9``), the folder stays. Recover it with
:func:`recover_recording` (``recover_recording("rec.npz.partial", save_to="rec.npz")``) or from the
command line with ``glove-teleop info rec.npz.partial --recover rec.npz``; only the samples not yet
flushed (fewer than ``chunk_samples``) are lost.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from glove.atomic import WriteError, atomic_write, signals_held
from glove.calibration import Calibration
from glove.errors import CalibrationError, RecordingError
from glove.gaps import StreamGaps
from glove.io.archive import Archive, ArchiveSpec, read_archive, write_archive
from glove.io.recording import (
    FORMAT_NAME,
    FORMAT_VERSION,
    NO_LABEL,
    Phase,
    Recording,
    check_header_fields,
    header_gaps,
)
from glove.layout import N_SENSORS, SAMPLE_PERIOD_S
from glove.sample import GloveSample
from glove.validation import loads_json, read_regular_file

logger = logging.getLogger(__name__)

PARTIAL_SUFFIX = ".partial"
HEADER_FILE = "header.json"

# One chunk file: the samples of one flush, and the writer's state (class names so far, drop
# counters, the gaps when the source counts them) as its JSON header.
CHUNK_SPEC = ArchiveSpec(
    name="glove-teleop-recording-chunk",
    version=1,
    noun="recording chunk",
    required=("t", "angles", "button", "label", "phase", "user"),
    optional=("raw",),
    compressed=False,
)


def partial_dir(path: str | os.PathLike) -> Path:
    """The side folder used while writing ``path``."""
    path = _npz(Path(path))
    return path.with_name(path.name + PARTIAL_SUFFIX)


def _npz(path: Path) -> Path:
    return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")


class RecordingWriter:
    """Appends samples and flushes them to disk every ``chunk_samples``.

    Args:
        path: the final recording file (``.npz`` appended when missing).
        calibration: the raw → degree map the samples were converted with.
        source: where the stream comes from (``"serial:/dev/ttyUSB0"``).
        period_s: nominal sample period [s].
        class_names: known class names (labels given to :meth:`append` extend them).
        user: default user id of the samples.
        meta: JSON-serialisable extras for the header.
        chunk_samples: samples per chunk file (the most an interruption can lose).
        overwrite: replace an existing final file (otherwise refused).

    Use as a context manager: leaving the block (normally or by an exception, Ctrl-C included)
    closes the writer, so the final file holds every sample appended.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        calibration: Calibration | None = None,
        source: str = "unknown",
        period_s: float = SAMPLE_PERIOD_S,
        class_names: tuple[str, ...] | list[str] = (),
        user: int = 0,
        meta: dict | None = None,
        chunk_samples: int = 1000,
        overwrite: bool = False,
    ) -> None:
        self.path = _npz(Path(path))
        self.partial = partial_dir(self.path)
        if int(chunk_samples) != chunk_samples or chunk_samples < 1:
            raise RecordingError(f"chunk_samples must be a positive integer, got {chunk_samples!r}")
        if not self.path.parent.is_dir():
            raise RecordingError(f"{self.path}: folder {self.path.parent} does not exist")
        if self.partial.exists():
            raise RecordingError(
                f"{self.partial} exists: an interrupted recording is there; recover it with "
                f"`glove-teleop info {self.partial} --recover OUT.npz` or remove the folder"
            )
        if self.path.exists() and not overwrite:
            raise RecordingError(f"{self.path} exists; choose another name or allow overwriting")
        self.chunk_samples = int(chunk_samples)
        self.user = int(user)
        self.class_names = [str(c) for c in class_names]
        self.dropped_bytes = 0
        self.dropped_records = 0
        self.gaps: StreamGaps | None = None
        self._header = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "source": str(source),
            "period_s": float(period_s),
            "calibration": (calibration or Calibration.default()).to_dict(),
            "meta": dict(meta or {}),
        }
        try:
            json.dumps(self._header)
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{self.path}: meta must be JSON-serialisable ({exc})") from None
        self._flushed = 0  # samples already in chunk files
        self._chunks = 0
        self._with_raw: bool | None = None
        self._last_t: float | None = None
        # One tuple per sample, appended in one step, so a Ctrl-C inside append() cannot leave the
        # columns of a half-added sample out of step.
        self._rows: list[tuple] = []
        self._closed = False
        self.partial.mkdir()
        with atomic_write(self.partial / HEADER_FILE) as f:
            f.write(json.dumps(self._header, indent=1).encode())

    def __len__(self) -> int:
        return self._flushed + len(self._rows)

    @property
    def closed(self) -> bool:
        return self._closed

    def append(
        self,
        sample: GloveSample,
        *,
        raw: np.ndarray | None = None,
        label: str | None = None,
        phase: Phase | int = Phase.UNKNOWN,
        user: int | None = None,
    ) -> None:
        """Add one sample (with its raw bytes when known, and optional ground truth)."""
        if self._closed:
            raise RecordingError(f"{self.path}: writer is closed")
        if not isinstance(sample, GloveSample):
            raise RecordingError(f"append expects a GloveSample, got {type(sample).__name__}")
        with_raw = raw is not None
        if self._with_raw is not None and with_raw != self._with_raw:
            raise RecordingError(
                f"{self.path}: sample {len(self)} {'has' if with_raw else 'lacks'} raw bytes but "
                f"the first sample {'did not' if with_raw else 'did'}; give raw for every sample "
                "or for none"
            )
        if with_raw:
            raw = np.asarray(raw)
            if raw.shape != (N_SENSORS,) or raw.dtype != np.uint8:
                raise RecordingError(
                    f"{self.path}: sample {len(self)}: raw must be uint8 ({N_SENSORS},), got "
                    f"{raw.dtype} {raw.shape}"
                )
        if self._last_t is not None and sample.t < self._last_t:
            raise RecordingError(
                f"{self.path}: sample {len(self)}: t={sample.t} is before the previous "
                f"{self._last_t}"
            )
        try:
            phase = int(Phase(int(phase)))
        except ValueError:
            raise RecordingError(
                f"{self.path}: sample {len(self)}: phase {phase!r} is not one of "
                f"{[p.name for p in Phase]}"
            ) from None
        user = self.user if user is None else int(user)
        # every check passed: now change state
        self._with_raw = with_raw
        if label is None:
            k = NO_LABEL
        else:
            label = str(label)
            if label not in self.class_names:
                self.class_names.append(label)
            k = self.class_names.index(label)
        self._rows.append(
            (
                sample.t,
                sample.angles,
                sample.button,
                k,
                phase,
                user,
                None if raw is None else raw.copy(),
            )
        )
        self._last_t = sample.t
        if len(self._rows) >= self.chunk_samples:
            self.flush()

    def set_dropped(self, dropped_bytes: int, dropped_records: int) -> None:
        """Record the source's cumulative drop counters (saved with the next chunk and the final
        file)."""
        self.dropped_bytes = int(dropped_bytes)
        self.dropped_records = int(dropped_records)

    def set_gaps(self, gaps: StreamGaps | None) -> None:
        """Record the source's gaps so far (saved with the next chunk and the final file);
        ``None``, the default: the source does not count them."""
        if gaps is not None and not isinstance(gaps, StreamGaps):
            raise RecordingError(
                f"{self.path}: gaps must be a StreamGaps, got {type(gaps).__name__}"
            )
        self.gaps = gaps

    def flush(self) -> None:
        """Write the buffered samples as the next chunk file (nothing when the buffer is empty)."""
        rows = self._rows
        if not rows:
            return
        n = len(rows)
        t, angles, button, label, phase, user, raw = zip(*rows, strict=True)
        arrays = {
            "t": np.array(t, np.float64),
            "angles": np.array(angles, np.float64).reshape(n, N_SENSORS),
            "button": np.array(button, bool),
            "label": np.array(label, np.int16),
            "phase": np.array(phase, np.uint8),
            "user": np.array(user, np.int32),
        }
        if self._with_raw:
            arrays["raw"] = np.array(raw, np.uint8).reshape(n, N_SENSORS)
        state: dict[str, Any] = {
            "class_names": self.class_names,
            "dropped_bytes": self.dropped_bytes,
            "dropped_records": self.dropped_records,
        }
        if self.gaps is not None:
            state["gaps"] = self.gaps.to_dict()
        path = self.partial / f"chunk-{self._chunks:06d}.npz"
        try:
            write_archive(path, CHUNK_SPEC, arrays, RecordingError, header=state)
        except WriteError as exc:
            raise self._unwritten(exc) from None
        self._chunks += 1
        self._flushed += n
        self._rows = []
        logger.debug("%s: chunk %d written (%d samples in all)", self.path, self._chunks, len(self))

    def discard(self) -> None:
        """Abandon the recording: remove the side folder, write nothing; the final file stays."""
        if not self._closed:
            shutil.rmtree(self.partial, ignore_errors=True)
            self._rows = []
            self._closed = True

    def close(self) -> Path:
        """Flush, write the final recording atomically and remove the side folder. Idempotent.

        SIGINT, SIGTERM and SIGHUP are held while it runs and delivered after it
        (:func:`glove.atomic.signals_held`): a second Ctrl-C cannot stop the final file half-way.

        Raises:
            WriteError: the final file (or the last chunk) could not be written (a full disk, an
                I/O error): nothing is published under the final name; the side folder is kept,
                with every chunk written so far, and the message names it.
        """
        if self._closed:
            return self.path
        with signals_held():
            self.flush()
            rec = dataclasses.replace(
                recover_recording(self.partial),
                class_names=tuple(self.class_names),
                dropped_bytes=self.dropped_bytes,
                dropped_records=self.dropped_records,
                gaps=self.gaps,
            )
            try:
                rec.save(self.path)
            except WriteError as exc:
                raise self._unwritten(exc) from None
            shutil.rmtree(self.partial)
        self._closed = True
        logger.info("%s: %d samples written", self.path, len(rec))
        return self.path

    def _unwritten(self, exc: WriteError) -> WriteError:
        """``exc`` saying that nothing is published and where the samples so far are."""
        head = str(exc) if str(exc).startswith(f"{self.path}:") else f"{self.path}: {exc}"
        return WriteError(
            f"{head}; the samples written so far are kept in {self.partial}/ (recover them with "
            f"`glove-teleop info {self.partial} --recover OUT.npz` once there is room)",
            exc.errno,
        )

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _read_chunk(path: Path, after_t: float) -> tuple[Archive, Recording]:
    """One chunk file, checked as a recording of its own that starts at ``after_t`` or later."""
    chunk = read_archive(path, CHUNK_SPEC, RecordingError)
    names = chunk.header.get("class_names")
    if not isinstance(names, list) or not all(isinstance(c, str) for c in names):
        chunk.fail(f"header class_names must be a list of strings, got {names!r:.80}")
    for k in ("dropped_bytes", "dropped_records"):
        v = chunk.header.get(k)
        if type(v) is not int or v < 0:
            chunk.fail(f"header {k} must be a non-negative integer, got {v!r:.80}")
    try:
        header_gaps("chunk", chunk.header)
    except RecordingError as exc:
        chunk.fail(str(exc).removeprefix("chunk: "))
    a = chunk.arrays
    try:
        part = Recording(
            t=a["t"],
            angles=a["angles"],
            button=a["button"],
            label=a["label"],
            phase=a["phase"],
            user=a["user"],
            class_names=tuple(names),
            raw=a.get("raw"),
        )
    except (RecordingError, TypeError, ValueError) as exc:
        chunk.fail(str(exc).removeprefix("recording from 'unknown': "))
    if len(part) and part.t[0] < after_t:
        chunk.fail(f"t starts at {part.t[0]}, before the previous chunk's end {after_t}")
    return chunk, part


def recover_recording(
    path: str | os.PathLike, save_to: str | os.PathLike | None = None
) -> Recording:
    """Rebuild a recording from a writer's side folder (``rec.npz.partial`` or ``rec.npz``).

    Every readable chunk is kept, in order; a damaged one (unreadable, or one whose times start
    before the previous chunk's end) is skipped with a warning and named in
    ``meta["recovery"]``: ``chunks_read``, ``chunks_found`` and ``skipped`` (``"<chunk>: <why>"``
    each). The samples of a skipped chunk are lost; the recording then has a gap in ``t`` there,
    which ``info`` reports.

    Args:
        path: the ``.partial`` folder, or the final path whose ``.partial`` folder to read.
        save_to: also write the recovered recording there (atomically).
    """
    path = Path(path)
    folder = path if path.is_dir() else partial_dir(path)
    where = str(folder)
    if not folder.is_dir():
        raise RecordingError(f"{where}: no such partial-recording folder")
    if not (folder / HEADER_FILE).exists():
        raise RecordingError(f"{where}: no {HEADER_FILE}; not a partial recording folder")
    raw_header = read_regular_file(
        folder / HEADER_FILE, f"{where}/{HEADER_FILE}", RecordingError, max_bytes=2**24
    )
    header = loads_json(
        raw_header, f"{where}/{HEADER_FILE}", RecordingError, refusal="not readable JSON"
    )
    if (
        not isinstance(header, dict)
        or header.get("format") != FORMAT_NAME
        or type(header.get("version")) is not int  # true and 1.0 equal 1
        or header.get("version") != FORMAT_VERSION
    ):
        raise RecordingError(
            f"{where}/{HEADER_FILE}: not a {FORMAT_NAME} version {FORMAT_VERSION} header"
        )
    check_header_fields(f"{where}/{HEADER_FILE}", header)
    parts: dict[str, list[np.ndarray]] = {
        k: [] for k in ("t", "angles", "button", "label", "phase", "user", "raw")
    }
    state: dict[str, Any] = {"class_names": [], "dropped_bytes": 0, "dropped_records": 0}
    chunks = sorted(folder.glob("chunk-*.npz"))
    skipped: list[str] = []
    last_t = -np.inf
    for c in chunks:
        try:
            chunk, part = _read_chunk(c, last_t)
        except RecordingError as exc:  # a damaged chunk loses its own samples, never the others
            skipped.append(f"{c.name}: {exc}")
            logger.warning("%s: skipping damaged chunk %s", where, skipped[-1])
            continue
        for k in parts:
            v = getattr(part, k)
            if v is not None:
                parts[k].append(v)
        state = chunk.header
        if len(part):
            last_t = float(part.t[-1])
    n_chunks = len(parts["t"])
    raws = parts["raw"]
    try:
        calibration = Calibration.from_dict(
            header.get("calibration"), where=f"{where}/{HEADER_FILE} calibration"
        )
    except CalibrationError as exc:
        raise RecordingError(str(exc)) from None
    meta = dict(header.get("meta", {}))
    if skipped:
        meta["recovery"] = {
            "chunks_read": n_chunks,
            "chunks_found": len(chunks),
            "skipped": skipped,
        }

    def cat(k: str, dtype, shape=(0,)) -> np.ndarray:
        return np.concatenate(parts[k]) if parts[k] else np.zeros(shape, dtype)

    gaps = header_gaps(where, state)
    try:
        rec = Recording(
            t=cat("t", np.float64),
            angles=cat("angles", np.float64, (0, N_SENSORS)),
            button=cat("button", bool),
            label=cat("label", np.int16),
            phase=cat("phase", np.uint8),
            user=cat("user", np.int32),
            class_names=tuple(state["class_names"]),
            calibration=calibration,
            source=str(header.get("source", "unknown")),
            period_s=float(header.get("period_s", SAMPLE_PERIOD_S)),
            raw=np.concatenate(raws) if raws and len(raws) == n_chunks else None,
            dropped_bytes=int(state["dropped_bytes"]),
            dropped_records=int(state["dropped_records"]),
            meta=meta,
            gaps=gaps,
        )
    except RecordingError as exc:  # a header value only the constructor checks (period_s 0)
        msg = str(exc)
        source = f"recording from {str(header.get('source', 'unknown'))!r}: "
        raise RecordingError(f"{where}/{HEADER_FILE}: {msg.removeprefix(source)}") from None
    if save_to is not None:
        rec.save(save_to)
    return rec
