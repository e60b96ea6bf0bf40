"""Labelling a recording from a file of (start, end, class) intervals (``glove-teleop label``).

The intervals file is CSV: one interval per line, ``start_s,end_s,class[,phase]``, times [s] on
the recording's own sample clock (the ``t`` of ``info``), ``phase`` one of ``hold`` (the default),
``transition`` or ``rest``. A first line whose first field is not a number is a header; blank
lines and lines starting with ``#`` are skipped::

    start_s,end_s,class,phase
    1.20,2.35,G2
    2.35,2.90,T2-1,transition
    2.90,4.10,G1

A sample is in an interval when ``start_s <= t < end_s``; samples in none are left unlabelled
(no class, phase UNKNOWN). Intervals may come in any order but must not overlap, must be
``start_s < end_s``, and each must hold at least one sample of the recording.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from glove.errors import RecordingError
from glove.io.recording import META_NONGESTURE_CLASSES, NO_LABEL, Phase, Recording
from glove.validation import read_regular_file

__all__ = ["Interval", "LabelReport", "apply_intervals", "load_intervals"]

_PHASES = {"hold": Phase.HOLD, "transition": Phase.TRANSITION, "rest": Phase.REST}
_CLASS = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


@dataclass(frozen=True)
class Interval:
    """One labelled stretch of a recording: ``start_s <= t < end_s`` is ``name`` in ``phase``;
    ``line`` is its line in the intervals file (for messages)."""

    start_s: float
    end_s: float
    name: str
    phase: Phase = Phase.HOLD
    line: int = 0


@dataclass(frozen=True)
class LabelReport:
    """What :func:`apply_intervals` did: samples labelled, per class, of the total."""

    samples: int
    labelled: int
    intervals: int
    per_class: dict[str, int]


def load_intervals(path: str | os.PathLike) -> list[Interval]:
    """The intervals of the CSV file ``path`` (see the module docstring), in the file's order.

    Raises:
        RecordingError: a missing or unreadable file, or a malformed line, naming the file, the
            line and what was expected; overlapping intervals, naming both lines.
    """
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such intervals file")
    raw = read_regular_file(path, str(path), RecordingError, max_bytes=2**28)  # a FIFO would hang
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: cannot read the intervals file ({exc})") from None
    out: list[Interval] = []
    first = True
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        fields = [f.strip() for f in row]
        if not fields or not any(fields) or fields[0].startswith("#"):
            continue
        where = f"{path}: line {lineno}"
        if first:
            first = False
            try:
                float(fields[0])
            except ValueError:
                continue  # a header
        if len(fields) not in (3, 4):
            raise RecordingError(
                f"{where}: expected 'start_s,end_s,class[,phase]', got {len(fields)} field(s)"
            )
        try:
            start, end = float(fields[0]), float(fields[1])
        except ValueError:
            raise RecordingError(
                f"{where}: expected start_s and end_s in seconds, got {fields[0]!r}, {fields[1]!r}"
            ) from None
        if not (math.isfinite(start) and math.isfinite(end)) or not start < end:
            raise RecordingError(
                f"{where}: expected finite times with start_s < end_s, got "
                f"{fields[0]} .. {fields[1]}"
            )
        name = fields[2]
        if not _CLASS.match(name):
            raise RecordingError(
                f"{where}: class {name!r}: expected a name of letters, digits, '_', '.', '+' or "
                "'-' (e.g. G2)"
            )
        phase_text = fields[3].lower() if len(fields) == 4 and fields[3] else "hold"
        if phase_text not in _PHASES:
            raise RecordingError(
                f"{where}: phase {fields[3]!r}: expected one of {', '.join(_PHASES)}"
            )
        out.append(Interval(start, end, name, _PHASES[phase_text], lineno))
    if not out:
        raise RecordingError(f"{path}: no intervals (expected lines 'start_s,end_s,class')")
    ordered = sorted(out, key=lambda iv: iv.start_s)
    for a, b in zip(ordered, ordered[1:], strict=False):
        if b.start_s < a.end_s:
            raise RecordingError(
                f"{path}: line {b.line} ({b.start_s:g}-{b.end_s:g} s, {b.name}) overlaps line "
                f"{a.line} ({a.start_s:g}-{a.end_s:g} s, {a.name})"
            )
    return out


def apply_intervals(
    rec: Recording,
    intervals: list[Interval],
    *,
    nongestures: tuple[str, ...] = (),
    where: str = "recording",
) -> tuple[Recording, LabelReport]:
    """``rec`` with its labels and phases set from ``intervals`` (every earlier label replaced).

    Args:
        nongestures: class names to mark as non-gestures (net 2's classes, in the recording's
            meta); each must be a class of the intervals.
        where: how messages name the recording (its file).

    Raises:
        RecordingError: an interval that holds no sample of the recording (naming its line and
            the recording's time span), or a non-gesture that no interval names.
    """
    n = len(rec)
    if n == 0:
        raise RecordingError(f"{where}: the recording has no samples to label")
    t = np.asarray(rec.t)
    names: list[str] = []
    for iv in sorted(intervals, key=lambda iv: iv.start_s):
        if iv.name not in names:
            names.append(iv.name)
    unknown = [c for c in nongestures if c not in names]
    if unknown:
        raise RecordingError(
            f"{where}: non-gesture class(es) {', '.join(unknown)} are in no interval "
            f"(the intervals name {', '.join(names)})"
        )
    label = np.full(n, NO_LABEL, np.int16)
    phase = np.full(n, int(Phase.UNKNOWN), np.uint8)
    per_class = dict.fromkeys(names, 0)
    for iv in intervals:
        inside = (t >= iv.start_s) & (t < iv.end_s)
        k = int(inside.sum())
        if k == 0:
            raise RecordingError(
                f"{where}: interval of line {iv.line} ({iv.start_s:g}-{iv.end_s:g} s, {iv.name}) "
                f"holds no sample; the recording spans {t[0]:.3f}-{t[-1]:.3f} s"
            )
        label[inside] = names.index(iv.name)
        phase[inside] = int(iv.phase)
        per_class[iv.name] += k
    meta = dict(rec.meta)
    meta.pop(META_NONGESTURE_CLASSES, None)
    meta.pop("non_gesture_classes", None)  # its older spelling: the old labels are gone
    if nongestures:
        meta[META_NONGESTURE_CLASSES] = list(nongestures)
    out = dataclasses.replace(rec, label=label, phase=phase, class_names=tuple(names), meta=meta)
    labelled = int((label != NO_LABEL).sum())
    return out, LabelReport(n, labelled, len(intervals), per_class)
