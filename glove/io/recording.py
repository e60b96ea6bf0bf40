"""The one on-disk format for glove streams (``.npz``, version 1) and its in-memory form,
``Recording``.

A file is a NumPy ``.npz`` archive, read with ``allow_pickle=False``, holding:

=============  ===========  ======================================================================
array          dtype/shape  meaning
=============  ===========  ======================================================================
``header``     uint8 (B,)   UTF-8 JSON: ``format``, ``version``, ``source``, ``period_s``,
                            ``class_names``, ``calibration``, ``dropped_bytes``,
                            ``dropped_records``, ``meta``; optional ``gaps``
                            (:class:`~glove.gaps.StreamGaps`; absent: not recorded)
``t``          f8 (N,)      sample time [s] from the sample clock, non-decreasing
``angles``     f8 (N, 22)   joint angles [deg], :mod:`glove.layout` order
``button``     bool (N,)    glove button
``label``      i2 (N,)      ground-truth class index into ``class_names``; -1 = no class / unknown
``phase``      u1 (N,)      ground-truth :class:`Phase`
``user``       i4 (N,)      user id of each sample
``raw``        u1 (N, 22)   optional: the raw sensor bytes the angles came from
=============  ===========  ======================================================================

Writes are atomic (temporary file in the same folder, then rename).
"""

from __future__ import annotations

import enum
import json
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from glove.calibration import Calibration
from glove.errors import CalibrationError, RecordingError
from glove.gaps import StreamGaps
from glove.io.archive import ArchiveSpec, read_archive, write_archive
from glove.layout import N_SENSORS, SAMPLE_PERIOD_S
from glove.sample import GloveSample
from glove.validation import (
    MAX_JSON_INT,
    check_text,
    loads_json,
    require_dict,
    require_int,
    require_str,
)

FORMAT_NAME = "glove-teleop-recording"
FORMAT_VERSION = 1
NO_LABEL = -1
META_NONGESTURE_CLASSES = "nongesture_classes"  # meta key: labelled classes that are non-gestures


class Phase(enum.IntEnum):
    """Ground-truth phase of a sample."""

    UNKNOWN = 0
    HOLD = 1
    TRANSITION = 2
    REST = 3


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Recording:
    """A glove stream with optional per-sample ground truth. Arrays are read-only copies.

    Attributes:
        t: (N,) sample times [s].
        angles: (N, 22) joint angles [deg].
        button: (N,) button state.
        label: (N,) class index into ``class_names`` or ``NO_LABEL``.
        phase: (N,) :class:`Phase` values.
        user: (N,) user id per sample.
        class_names: names of the classes that ``label`` indexes.
        calibration: the raw → degree map applied at the source.
        source: where the stream came from (``"serial:/dev/ttyUSB0"``, ``"sim"``, ``"uc2017"``, …).
        period_s: nominal sample period [s].
        raw: optional (N, 22) uint8 raw bytes.
        dropped_bytes: bytes discarded while resynchronising (serial sources).
        dropped_records: records discarded as torn or invalid (serial sources).
        meta: free-form JSON-serialisable extras (seed, script, simulator settings, …).
        gaps: the gaps the source counted while it was recorded (torn or garbled records,
            silences: ``record`` from a serial glove); ``None``: not recorded (an older file, or
            a source that does not count them) — not the same as no gaps.
    """

    t: np.ndarray
    angles: np.ndarray
    button: np.ndarray
    # None: the default (no label, UNKNOWN phase, user 0); __post_init__ always stores an array
    label: np.ndarray = None  # type: ignore[assignment]
    phase: np.ndarray = None  # type: ignore[assignment]
    user: np.ndarray = None  # type: ignore[assignment]
    class_names: tuple[str, ...] = ()
    calibration: Calibration = field(default_factory=Calibration.default)
    source: str = "unknown"
    period_s: float = SAMPLE_PERIOD_S
    raw: np.ndarray | None = None
    dropped_bytes: int = 0
    dropped_records: int = 0
    meta: dict = field(default_factory=dict)
    gaps: StreamGaps | None = None

    def __post_init__(self) -> None:
        where = f"recording from {self.source!r}"
        t = np.array(self.t, dtype=np.float64).reshape(-1)
        n = t.shape[0]
        angles = np.array(self.angles, dtype=np.float64)
        if angles.shape != (n, N_SENSORS):
            raise RecordingError(
                f"{where}: angles must have shape ({n}, {N_SENSORS}), got {angles.shape}"
            )
        button = np.array(self.button).reshape(-1)
        if button.shape != (n,):
            raise RecordingError(f"{where}: button must have {n} entries, got {button.shape[0]}")
        label = (
            np.full(n, NO_LABEL, np.int16)
            if self.label is None
            else _as_int(where, "label", self.label, np.int16)
        )
        phase = (
            np.zeros(n, np.uint8)
            if self.phase is None
            else _as_int(where, "phase", self.phase, np.uint8)
        )
        user = (
            np.zeros(n, np.int32)
            if self.user is None
            else _as_int(where, "user", self.user, np.int32)
        )
        for name, arr in (("label", label), ("phase", phase), ("user", user)):
            if arr.shape != (n,):
                raise RecordingError(f"{where}: {name} must have shape ({n},), got {arr.shape}")
        raw = None
        if self.raw is not None:
            raw = np.array(self.raw)
            if raw.shape != (n, N_SENSORS) or raw.dtype != np.uint8:
                raise RecordingError(
                    f"{where}: raw must be uint8 of shape ({n}, {N_SENSORS}), got {raw.dtype} "
                    f"{raw.shape}"
                )
        object.__setattr__(self, "class_names", tuple(str(c) for c in self.class_names))
        _check(where, t, angles, button, label, phase, self.class_names, float(self.period_s))
        object.__setattr__(self, "t", _readonly(t))
        object.__setattr__(self, "angles", _readonly(angles))
        object.__setattr__(self, "button", _readonly(button.astype(bool)))
        object.__setattr__(self, "label", _readonly(label))
        object.__setattr__(self, "phase", _readonly(phase))
        object.__setattr__(self, "user", _readonly(user))
        object.__setattr__(self, "raw", None if raw is None else _readonly(raw))
        object.__setattr__(self, "period_s", float(self.period_s))
        object.__setattr__(self, "dropped_bytes", int(self.dropped_bytes))
        object.__setattr__(self, "dropped_records", int(self.dropped_records))
        try:
            text = json.dumps(self.meta, allow_nan=False)  # NaN and Infinity are not JSON
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{where}: meta must be JSON-serialisable ({exc})") from None
        # what load_recording would refuse is refused here, so a saved file always loads back
        loads_json(text, where, RecordingError, refusal="meta would not load back")
        for i, c in enumerate(self.class_names):
            check_text(c, f"class_names[{i}]", where, RecordingError, control_ok=True)
        check_text(str(self.source), "source", where, RecordingError, control_ok=True)
        for k in ("dropped_bytes", "dropped_records"):
            if not 0 <= getattr(self, k) <= MAX_JSON_INT:
                raise RecordingError(
                    f"{where}: {k} is {getattr(self, k)}, expected 0 to {MAX_JSON_INT}"
                )
        if self.gaps is not None and not isinstance(self.gaps, StreamGaps):
            raise RecordingError(
                f"{where}: gaps must be a StreamGaps or None, got {type(self.gaps).__name__}"
            )

    # ----------------------------------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self) else 0.0

    @property
    def has_truth(self) -> bool:
        """Whether the recording carries ground truth (any label or any known phase)."""
        return bool(np.any(self.label != NO_LABEL) or np.any(self.phase != Phase.UNKNOWN))

    def label_of(self, i: int) -> str | None:
        """Class name of sample ``i``, or ``None``."""
        k = int(self.label[i])
        return None if k == NO_LABEL else self.class_names[k]

    def samples(self) -> Iterator[GloveSample]:
        """The stream as :class:`GloveSample` objects."""
        for i in range(len(self)):
            yield GloveSample(float(self.t[i]), self.angles[i], bool(self.button[i]))

    def select(self, mask_or_index: np.ndarray | slice) -> Recording:
        """A recording of a subset of the samples (boolean mask, index array or slice)."""
        idx = mask_or_index
        return Recording(
            t=self.t[idx],
            angles=self.angles[idx],
            button=self.button[idx],
            label=self.label[idx],
            phase=self.phase[idx],
            user=self.user[idx],
            class_names=self.class_names,
            calibration=self.calibration,
            source=self.source,
            period_s=self.period_s,
            raw=None if self.raw is None else self.raw[idx],
            dropped_bytes=self.dropped_bytes,
            dropped_records=self.dropped_records,
            meta=dict(self.meta),
            gaps=self.gaps,  # the gaps of the stream the subset was taken from
        )

    @classmethod
    def from_samples(
        cls,
        samples: Iterable[GloveSample],
        *,
        labels: Sequence[str | None] | None = None,
        phases: Sequence[int] | None = None,
        user: int | Sequence[int] = 0,
        class_names: Sequence[str] | None = None,
        **header: Any,
    ) -> Recording:
        """Build a recording from samples; ``labels`` are class names (or ``None``) per sample."""
        samples = list(samples)
        n = len(samples)
        t = np.array([s.t for s in samples], dtype=np.float64)
        angles = np.array([s.angles for s in samples], dtype=np.float64).reshape(n, N_SENSORS)
        button = np.array([s.button for s in samples], dtype=bool)
        names = list(class_names or [])
        label = np.full(n, NO_LABEL, np.int16)
        if labels is not None:
            if len(labels) != n:
                raise RecordingError(f"labels: expected {n} entries, got {len(labels)}")
            for name in labels:
                if name is not None and name not in names:
                    names.append(name)
            label = np.array([NO_LABEL if x is None else names.index(x) for x in labels], np.int16)
        users = np.full(n, user, np.int32) if np.isscalar(user) else np.asarray(user, np.int32)
        return cls(
            t=t,
            angles=angles,
            button=button,
            label=label,
            phase=np.zeros(n, np.uint8) if phases is None else np.asarray(phases, np.uint8),
            user=users,
            class_names=tuple(names),
            **header,
        )

    @staticmethod
    def concatenate(recordings: Sequence[Recording], source: str | None = None) -> Recording:
        """Join recordings end to end: time restarts one period after the previous end, classes
        are merged."""
        if not recordings:
            raise RecordingError("concatenate: expected at least one recording")
        names: list[str] = []
        for r in recordings:
            names += [c for c in r.class_names if c not in names]
        parts: dict[str, list[np.ndarray]] = {
            k: [] for k in ("t", "angles", "button", "label", "phase", "user")
        }
        offset = 0.0
        starts = list(np.cumsum([0] + [len(r) for r in recordings[:-1]]).tolist())
        for r in recordings:
            remap = np.array([names.index(c) for c in r.class_names] + [NO_LABEL], np.int16)
            t = r.t - (r.t[0] if len(r) else 0.0) + offset
            parts["t"].append(t)
            parts["angles"].append(r.angles)
            parts["button"].append(r.button)
            parts["label"].append(remap[r.label])  # NO_LABEL (-1) indexes the trailing sentinel
            parts["phase"].append(r.phase)
            parts["user"].append(r.user)
            if len(r):
                offset = float(t[-1]) + r.period_s
        first = recordings[0]
        raws = [r.raw for r in recordings if r.raw is not None]
        return Recording(
            **{k: np.concatenate(v) for k, v in parts.items()},
            class_names=tuple(names),
            calibration=first.calibration,
            source=source or first.source,
            period_s=first.period_s,
            raw=np.concatenate(raws) if len(raws) == len(recordings) else None,
            dropped_bytes=sum(r.dropped_bytes for r in recordings),
            dropped_records=sum(r.dropped_records for r in recordings),
            meta=dict(first.meta),
            gaps=StreamGaps.join([r.gaps for r in recordings], starts),
        )

    # ----------------------------------------------------------------------------------------------
    def header(self) -> dict:
        header = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "source": self.source,
            "period_s": self.period_s,
            "class_names": list(self.class_names),
            "calibration": self.calibration.to_dict(),
            "dropped_bytes": self.dropped_bytes,
            "dropped_records": self.dropped_records,
            "meta": self.meta,
        }
        if self.gaps is not None:  # optional: absent means not recorded
            header["gaps"] = self.gaps.to_dict()
        return header

    def save(self, path: str | os.PathLike) -> Path:
        """Write the recording atomically to ``path`` (``.npz`` is appended when missing)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays: dict[str, np.ndarray] = {
            "t": self.t,
            "angles": self.angles,
            "button": self.button,
            "label": self.label,
            "phase": self.phase,
            "user": self.user,
        }
        if self.raw is not None:
            arrays["raw"] = self.raw
        return write_archive(path, RECORDING_SPEC, arrays, RecordingError, header=self.header())

    @classmethod
    def load(cls, path: str | os.PathLike) -> Recording:
        """Read and validate a recording file; any problem is a :class:`RecordingError` naming
        the file."""
        return load_recording(path)


def _as_int(where: str, name: str, value: object, dtype: type[np.integer]) -> np.ndarray:
    """``value`` as ``dtype``, refused when a value is not an integer or outside the dtype's range.

    A plain cast wraps (phase 257 would become 1 = HOLD, label 65535 would become -1 = no label).
    """
    a = np.asarray(value)
    if a.dtype == dtype:
        return np.array(a)
    if a.dtype.kind not in "biuf":
        raise RecordingError(f"{where}: {name} must hold integers, got dtype {a.dtype}")
    if a.dtype.kind == "f":
        bad = ~np.isfinite(a) | (a != np.round(a))
        if np.any(bad):
            i = int(np.flatnonzero(bad.reshape(-1))[0])
            raise RecordingError(
                f"{where}: {name}[{i}]={a.reshape(-1)[i].item()!r} is not an integer"
            )
    info = np.iinfo(dtype)
    out = (a < info.min) | (a > info.max)
    if np.any(out):
        i = int(np.flatnonzero(out.reshape(-1))[0])
        raise RecordingError(
            f"{where}: {name}[{i}]={a.reshape(-1)[i]} is outside the range of "
            f"{np.dtype(dtype).name} ({info.min} to {info.max})"
        )
    return a.astype(dtype)


# A glove samples at tens of Hz: a period above 1 s (or a non-positive one) is a damaged header, and
# 1e308 s would make every time derived from it overflow.
MAX_PERIOD_S = 1.0


def _check(where, t, angles, button, label, phase, class_names, period_s) -> None:
    if not np.isfinite(period_s) or not 0 < period_s <= MAX_PERIOD_S:
        raise RecordingError(
            f"{where}: period_s must be a positive number of seconds, got {period_s!r} "
            f"(expected (0, {MAX_PERIOD_S:g}] s)"
        )
    if not np.all(np.isfinite(t)):
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise RecordingError(f"{where}: t[{i}] is not finite ({float(t[i])!r})")
    if t.size > 1 and np.any(np.diff(t) < 0):
        i = int(np.flatnonzero(np.diff(t) < 0)[0]) + 1
        raise RecordingError(
            f"{where}: t must not decrease, but t[{i}]={t[i]} < t[{i - 1}]={t[i - 1]}"
        )
    bad = ~np.isfinite(angles)
    if np.any(bad):
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise RecordingError(f"{where}: angles[{i}, {j}] is not finite (sample {i}, channel {j})")
    if button.dtype != bool and not np.all(np.isin(button, (0, 1))):
        raise RecordingError(f"{where}: button must be boolean (0/1)")
    if label.size and (label.min() < NO_LABEL or label.max() >= len(class_names)):
        i = int(np.flatnonzero((label < NO_LABEL) | (label >= len(class_names)))[0])
        raise RecordingError(
            f"{where}: label[{i}]={label[i]} is not -1 or an index into the {len(class_names)} "
            "class names"
        )
    valid = {int(p) for p in Phase}
    if phase.size and not set(np.unique(phase).tolist()) <= valid:
        i = int(np.flatnonzero(~np.isin(phase, list(valid)))[0])
        raise RecordingError(f"{where}: phase[{i}]={phase[i]} is not one of {sorted(valid)}")


HEADER_FIELDS = (
    "source",
    "period_s",
    "class_names",
    "calibration",
    "dropped_bytes",
    "dropped_records",
    "meta",
)
"""The header fields every ``.npz`` recording has carried since version 1 (``gaps`` came later)."""


def check_header_fields(where: str, header: dict, *, complete: bool = False) -> None:
    """Types and bounds of the header fields (a wrong type would otherwise be silently coerced, or
    raise from deep inside the constructor); with ``complete``, every one of
    :data:`HEADER_FIELDS` must be present (a lost ``period_s`` must not fall back to 15 ms)."""
    if complete:
        missing = [k for k in HEADER_FIELDS if k not in header]
        if missing:
            raise RecordingError(
                f"{where}: header misses field(s) {', '.join(missing)}; every recording file "
                f"carries them (a damaged header?)"
            )
    names = header.get("class_names", [])
    if not isinstance(names, list) or not all(isinstance(c, str) for c in names):
        raise RecordingError(
            f"{where}: header class_names must be a list of strings, got {names!r:.80}"
        )
    where = f"{where}: header"
    for i, c in enumerate(names):  # CR and LF are legal in a class name (the CSV quotes them)
        check_text(c, f"class_names[{i}]", where, RecordingError, control_ok=True)
    require_str(header, "source", where, RecordingError, default="", control_ok=True)
    # the range (0, 1] s is the constructor's to check; the JSON parser already bounds the number
    period = header.get("period_s", SAMPLE_PERIOD_S)
    if isinstance(period, bool) or not isinstance(period, (int, float)):
        raise RecordingError(f"{where} period_s must be a number of seconds, got {period!r:.80}")
    for k in ("dropped_bytes", "dropped_records"):
        require_int(header, k, where, RecordingError, lo=0, hi=MAX_JSON_INT, default=0)
    require_dict(header, "meta", where, RecordingError, default={})


def header_gaps(where: str, header: dict) -> StreamGaps | None:
    """The header's optional ``gaps``: ``None`` when absent or null (not recorded)."""
    value = header.get("gaps")
    return None if value is None else StreamGaps.from_dict(value, where)


RECORDING_SPEC = ArchiveSpec(
    name=FORMAT_NAME,
    version=FORMAT_VERSION,
    noun="recording",
    required=("t", "angles", "button", "label", "phase", "user"),
    optional=("raw",),
)


def load_recording(path: str | os.PathLike) -> Recording:
    """Read and validate a recording file (see the module docstring for the format)."""
    path = Path(path)
    where = str(path)
    if path.is_dir() and path.name.endswith(".partial"):
        raise RecordingError(
            f"{where}: is the side folder of an interrupted recording; recover it with "
            f"`glove-teleop info {where} --recover OUT.npz` "
            f"(glove.io.recording_writer.recover_recording)"
        )
    archive = read_archive(path, RECORDING_SPEC, RecordingError)
    header, arrays = archive.header, archive.arrays
    for k, kind in (("t", "f"), ("angles", "f"), ("label", "i"), ("phase", "u"), ("user", "i")):
        if arrays[k].dtype.kind not in (kind, "i", "u") or (
            kind == "f" and arrays[k].dtype.kind != "f"
        ):
            raise RecordingError(
                f"{where}: array {k!r} has dtype {arrays[k].dtype}, expected a {kind}-kind array"
            )
    if arrays["t"].ndim != 1:
        raise RecordingError(f"{where}: array 't' must be 1-D, got shape {arrays['t'].shape}")
    n = arrays["t"].shape[0]
    if arrays["angles"].shape != (n, N_SENSORS):
        raise RecordingError(
            f"{where}: array 'angles' must have shape ({n}, {N_SENSORS}), got "
            f"{arrays['angles'].shape}"
        )
    for k in ("button", "label", "phase", "user"):
        if arrays[k].shape != (n,):
            raise RecordingError(
                f"{where}: array {k!r} must have shape ({n},), got {arrays[k].shape}"
            )
    check_header_fields(where, header, complete=True)
    gaps = header_gaps(where, header)
    try:
        calibration = Calibration.from_dict(
            header.get("calibration"), where=f"{where}: header calibration"
        )
    except CalibrationError as exc:
        raise RecordingError(str(exc)) from None
    try:
        return Recording(
            t=arrays["t"],
            angles=arrays["angles"],
            button=arrays["button"],
            label=arrays["label"],
            phase=arrays["phase"],
            user=arrays["user"],
            class_names=tuple(header.get("class_names", ())),
            calibration=calibration,
            source=str(header.get("source", "unknown")),
            period_s=float(header.get("period_s", SAMPLE_PERIOD_S)),
            raw=arrays.get("raw"),
            dropped_bytes=int(header.get("dropped_bytes", 0)),
            dropped_records=int(header.get("dropped_records", 0)),
            meta=dict(header.get("meta", {})),
            gaps=gaps,
        )
    except RecordingError as exc:
        msg = str(exc).replace(f"recording from {str(header.get('source', 'unknown'))!r}", where, 1)
        raise RecordingError(msg) from None
    except (TypeError, ValueError) as exc:
        raise RecordingError(f"{where}: malformed header field ({exc})") from None
