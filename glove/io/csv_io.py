"""CSV export and import of recordings, for spreadsheets and other tools.

Layout (UTF-8, comma-separated, CRLF line ends, one sample per row)::

    # glove-teleop-recording {"format": ..., "version": 1, "class_names": [...], ...}
    t_s,thumb_rot_deg,...,wrist_yaw_deg,button,label,phase,user[,raw_thumb_rot,...,raw_wrist_yaw]
    0.0,12.5,...,0,open,HOLD,1[,40,...]

* Line 1 is ``#`` + the recording's JSON header (the same fields as the ``.npz`` header); it is
  optional on import (a file from another tool may start with the column line; defaults are then
  used).
* Floats are written with ``repr`` so they read back bit for bit; ``button`` is 0/1; ``label`` is
  the class name, empty for no class; ``phase`` is the :class:`~glove.io.recording.Phase` name (a
  number is accepted too); ``raw_*`` columns are present when the recording holds raw bytes.

``save_csv`` then ``load_csv`` gives back exactly the recording ``save``/``load_recording`` would.
Errors name the file, line and column.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from glove.atomic import atomic_write
from glove.calibration import Calibration
from glove.errors import CalibrationError, RecordingError
from glove.io.recording import (
    FORMAT_NAME,
    FORMAT_VERSION,
    NO_LABEL,
    Phase,
    Recording,
    check_header_fields,
    header_gaps,
)
from glove.layout import CHANNEL_NAMES, N_SENSORS, SAMPLE_PERIOD_S
from glove.validation import loads_json, read_regular_file

MAX_CSV_BYTES = 2**30
"""The largest CSV recording read (1 GiB, some 15 hours at 66.7 Hz with raw counts)."""

ANGLE_COLUMNS = tuple(f"{n}_deg" for n in CHANNEL_NAMES)
RAW_COLUMNS = tuple(f"raw_{n}" for n in CHANNEL_NAMES)
BASE_COLUMNS = ("t_s", *ANGLE_COLUMNS, "button", "label", "phase", "user")
_PHASE_NAMES = {p.name: int(p) for p in Phase}


def columns(with_raw: bool) -> tuple[str, ...]:
    """The column line of a CSV recording."""
    return BASE_COLUMNS + (RAW_COLUMNS if with_raw else ())


def save_csv(recording: Recording, path: str | os.PathLike) -> Path:
    """Write ``recording`` as CSV, atomically (temp file + rename). Returns the path."""
    path = Path(path)
    if any(name == "" for name in recording.class_names):
        raise RecordingError(
            f"{path}: a class name is empty; an empty label means 'no class' in CSV"
        )
    buf = io.StringIO()
    # CRLF (RFC 4180): the csv module then quotes a class name holding a bare CR or LF.
    buf.write("# " + json.dumps(recording.header()) + "\r\n")
    w = csv.writer(buf, lineterminator="\r\n")
    raw = recording.raw
    with_raw = raw is not None
    w.writerow(columns(with_raw))
    names = recording.class_names
    phases = {int(p): p.name for p in Phase}
    for i in range(len(recording)):
        k = int(recording.label[i])
        row = [repr(float(recording.t[i]))]
        row += [repr(float(v)) for v in recording.angles[i]]
        row += [
            "1" if recording.button[i] else "0",
            "" if k == NO_LABEL else names[k],
            phases[int(recording.phase[i])],
            str(int(recording.user[i])),
        ]
        if raw is not None:
            row += [str(int(v)) for v in raw[i]]
        w.writerow(row)
    with atomic_write(path, "w", encoding="utf-8", newline="") as f:
        f.write(buf.getvalue())
    return path


def _header(where: str, line: str) -> dict:
    header = loads_json(
        line[1:].strip(),
        f"{where}, line 1",
        RecordingError,
        refusal="the '#' header line is not JSON",
    )
    if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
        raise RecordingError(f"{where}, line 1: header format is not {FORMAT_NAME!r}")
    version = header.get("version")
    if type(version) is not int or version != FORMAT_VERSION:  # true and 1.0 equal 1
        raise RecordingError(
            f"{where}, line 1: unknown recording version {version!r:.40}; "
            f"this build reads version {FORMAT_VERSION}"
        )
    check_header_fields(f"{where}, line 1", header)
    return header


class _Cells(NamedTuple):
    """The data rows as arrays, one row per sample."""

    t: np.ndarray
    angles: np.ndarray
    button: np.ndarray
    label: np.ndarray
    phase: np.ndarray
    user: np.ndarray
    raw: np.ndarray | None


def load_csv(path: str | os.PathLike) -> Recording:
    """Read a CSV recording (see the module docstring); any problem is a :class:`RecordingError`.

    The steps: the text (:func:`_read_text`), the header line, the rows (:func:`_rows`), the column
    line (:func:`_columns`), the cells (:func:`_cells`) and the recording (:func:`_recording`).
    """
    path = Path(path)
    where = str(path)
    text = _read_text(path, where)
    first = 0
    header: dict = {}
    if text.startswith("#"):
        line, _, text = text.partition("\n")
        header = _header(where, line)
        first = 1
    rows = _rows(text, first, where)
    cols, idx, has_raw = _columns(rows, where)
    arrays, class_names = _cells(rows[1:], cols, idx, all(has_raw), header, where)
    return _recording(path, where, header, arrays, class_names)


def _read_text(path: Path, where: str) -> str:
    if not path.exists():
        raise RecordingError(f"{where}: no such recording file")
    if path.is_dir():
        raise RecordingError(f"{where}: is a folder, expected a CSV recording")
    data = read_regular_file(path, where, RecordingError, max_bytes=MAX_CSV_BYTES)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{where}: not a readable UTF-8 CSV ({exc})") from None


def _rows(text: str, first: int, where: str) -> list[tuple[int, list[str]]]:
    """Every CSV row with the file line it starts on (``first``: lines before the text)."""
    rows: list[tuple[int, list[str]]] = []  # (line number where the row starts, cells)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        prev = 0
        for r in reader:
            rows.append((first + prev + 1, r))
            prev = reader.line_num
    except csv.Error as exc:
        raise RecordingError(
            f"{where}, line {first + reader.line_num}: malformed CSV ({exc})"
        ) from None
    return rows


def _columns(
    rows: list[tuple[int, list[str]]], where: str
) -> tuple[list[str], dict[str, int], list[bool]]:
    """The column line: the names, their indices, and which raw columns are present."""
    if not rows:
        raise RecordingError(f"{where}: no column line; expected {','.join(BASE_COLUMNS[:3])},...")
    col_line, col_cells = rows[0]
    cols = [c.strip() for c in col_cells]
    missing = [c for c in BASE_COLUMNS[: 1 + N_SENSORS] if c not in cols]
    if missing:
        raise RecordingError(f"{where}, line {col_line}: missing column(s) {', '.join(missing)}")
    known = set(BASE_COLUMNS) | set(RAW_COLUMNS)
    unknown = [c for c in cols if c not in known]
    if unknown:
        raise RecordingError(f"{where}, line {col_line}: unknown column(s) {', '.join(unknown)}")
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if dup:
        raise RecordingError(f"{where}, line {col_line}: duplicate column(s) {', '.join(dup)}")
    has_raw = [c in cols for c in RAW_COLUMNS]
    if any(has_raw) and not all(has_raw):
        raise RecordingError(f"{where}, line {col_line}: raw columns must be all 22 or none")
    idx = {c: i for i, c in enumerate(cols)}

    return cols, idx, has_raw


def _cells(
    data_rows: list[tuple[int, list[str]]],
    cols: list[str],
    idx: dict[str, int],
    with_raw: bool,
    header: dict,
    where: str,
) -> tuple[_Cells, list[str]]:
    """The data rows, cell by cell (each bad cell named by line and column), as arrays; the class
    names (the header's, or in order of appearance for a file from another tool)."""
    class_names = [str(c) for c in header.get("class_names", [])]
    name_index = {c: i for i, c in enumerate(class_names)}
    data = [(lineno, r) for lineno, r in data_rows if r]
    n = len(data)
    t = np.empty(n)
    angles = np.empty((n, N_SENSORS))
    button = np.zeros(n, bool)
    label = np.full(n, NO_LABEL, np.int16)
    phase = np.zeros(n, np.uint8)
    user = np.zeros(n, np.int32)
    raw = np.empty((n, N_SENSORS), np.uint8) if with_raw else None
    for k, (lineno, r) in enumerate(data):
        if len(r) != len(cols):
            raise RecordingError(
                f"{where}, line {lineno}: expected {len(cols)} columns, got {len(r)}"
            )

        def cell(col: str, _r=r, _lineno=lineno) -> tuple[str, str]:
            return _r[idx[col]], f"{where}, line {_lineno}, column {idx[col] + 1} ({col})"

        t[k] = _float(*cell("t_s"))  # float() and int() ignore surrounding blanks
        for j, col in enumerate(ANGLE_COLUMNS):
            angles[k, j] = _float(*cell(col))
        if "button" in idx:
            v, at = cell("button")
            v = v.strip()
            if v not in ("0", "1", "True", "False", "true", "false"):
                raise RecordingError(f"{at}: expected 0 or 1, got {v!r}")
            button[k] = v in ("1", "True", "true")
        if "label" in idx:
            v, at = cell("label")
            if v:
                if v not in name_index:
                    if header:
                        raise RecordingError(
                            f"{at}: class {v!r} is not one of the header's class_names "
                            f"{class_names}"
                        )
                    name_index[v] = len(
                        class_names
                    )  # a file from another tool: classes by appearance
                    class_names.append(v)
                label[k] = name_index[v]
        if "phase" in idx:
            v, at = cell("phase")
            v = v.strip()
            if v in _PHASE_NAMES:
                phase[k] = _PHASE_NAMES[v]
            elif v.isascii() and v.isdigit() and len(v) <= 3 and int(v) in _PHASE_NAMES.values():
                phase[k] = int(v)
            elif v:
                raise RecordingError(
                    f"{at}: expected a phase ({', '.join(_PHASE_NAMES)}), got {v!r}"
                )
        if "user" in idx:
            v, at = cell("user")
            user[k] = _int(v, at, -(2**31), 2**31 - 1)
        if raw is not None:
            for j, c in enumerate(RAW_COLUMNS):
                v, at = cell(c)
                raw[k, j] = _int(v, at, 0, 255)
        if k and t[k] < t[k - 1]:
            raise RecordingError(
                f"{where}, line {lineno}: t_s={float(t[k])!r} is before the previous row's "
                f"{float(t[k - 1])!r}"
            )
    return _Cells(t, angles, button, label, phase, user, raw), class_names


def _recording(
    path: Path,
    where: str,
    header: dict,
    arrays: _Cells,
    class_names: list[str],
) -> Recording:
    """The :class:`Recording` of the parsed cells and the header's fields."""
    try:
        calibration = (
            Calibration.from_dict(
                header["calibration"], where=f"{where}, line 1: header calibration"
            )
            if "calibration" in header
            else Calibration.default()
        )
    except CalibrationError as exc:
        raise RecordingError(str(exc)) from None
    gaps = header_gaps(f"{where}, line 1", header)
    try:
        return Recording(
            t=arrays.t,
            angles=arrays.angles,
            button=arrays.button,
            label=arrays.label,
            phase=arrays.phase,
            user=arrays.user,
            class_names=tuple(class_names),
            calibration=calibration,
            source=str(header.get("source", f"csv:{path.name}")),
            period_s=float(header.get("period_s", SAMPLE_PERIOD_S)),
            raw=arrays.raw,
            dropped_bytes=int(header.get("dropped_bytes", 0)),
            dropped_records=int(header.get("dropped_records", 0)),
            meta=dict(header.get("meta", {})),
            gaps=gaps,
        )
    except (TypeError, ValueError) as exc:
        raise RecordingError(f"{where}, line 1: malformed header field ({exc})") from None
    except RecordingError as exc:
        raise RecordingError(f"{where}: {exc}") from None


def _float(v: str, at: str) -> float:
    try:
        x = float(v)
    except ValueError:
        raise RecordingError(f"{at}: expected a number, got {v!r}") from None
    if not math.isfinite(x):
        raise RecordingError(f"{at}: expected a finite number, got {v!r}")
    return x


def _int(v: str, at: str, lo: int, hi: int) -> int:
    try:
        x = int(v)
    except ValueError:
        raise RecordingError(f"{at}: expected an integer {lo}-{hi}, got {v!r}") from None
    if not lo <= x <= hi:
        raise RecordingError(f"{at}: expected an integer {lo}-{hi}, got {x}")
    return x
