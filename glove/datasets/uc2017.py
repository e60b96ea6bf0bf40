"""Import of the UC2017 static-gesture dataset (SG24, CyberGlove II, users 1–6) into labelled
arrays.

The CSV (shipped as ``glove/datasets/data/uc2017/sg24_users1-6.csv``, see its README and LICENSE)
has a header line ``user,gesture,s01,...,s22`` and one isolated hand-shape snapshot per row: the
user id (1–6), the class id (1–24; the dataset treats 1–18 as gestures and 19–24 as non-gestures)
and the 22 raw sensor bytes.

Two choices made here, since the dataset carries no true angles and no calibration:

* **Per-user calibration.** For each user and channel the robust raw range — the 2nd and 98th
  percentiles over all of that user's rows — is mapped linearly onto the channel's plausible joint
  range of :mod:`glove.layout` (2nd percentile → ``lo_deg``, 98th → ``hi_deg``). This normalises the
  person-to-person differences in counts per degree; the resulting "degrees" are comparable across
  users but are not goniometer-true. A channel whose robust range is narrower than
  :data:`MIN_RANGE_COUNTS` counts for a user (an almost constant sensor) falls back to the default
  gain (:meth:`Calibration.default`), centred on that user's median, so it never blows small noise
  up.
* **Raw value 0.** The CSV holds a few zeros (e.g. row 1, ``s17``) although the serial protocol
  never sends 0 (``0x00`` ends a record). They are **clipped to 1** (the smallest byte a sensor
  reports), both in ``raw`` and before calibration, so the data can be replayed through the serial
  emulator; the number of clipped values is kept in :attr:`UC2017Data.zeros_clipped`.
"""

from __future__ import annotations

import csv
import logging
import os
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from glove.calibration import RAW_MAX, RAW_MIN, Calibration
from glove.errors import DatasetError
from glove.io.recording import META_NONGESTURE_CLASSES, Phase, Recording
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG, SAMPLE_PERIOD_S

logger = logging.getLogger(__name__)

GESTURE_CLASSES = range(1, 19)
"""Class ids the dataset treats as (communicative) gestures: 1–18."""
NON_GESTURE_CLASSES = range(19, 25)
"""Class ids the dataset treats as outliers / non-gestures: 19–24."""
N_CLASSES = 24

HEADER = ("user", "gesture", *(f"s{i:02d}" for i in range(1, N_SENSORS + 1)))
"""The expected CSV header line, column by column."""

LOW_PERCENTILE = 2.0
HIGH_PERCENTILE = 98.0
MIN_RANGE_COUNTS = 8.0
"""A robust raw range narrower than this (counts) is treated as a near-constant sensor."""

SHIPPED_CSV = "data/uc2017/sg24_users1-6.csv"
"""The shipped CSV, package data of ``glove.datasets``."""

ENV_PATH = "GLOVE_TELEOP_UC2017"
"""Environment variable that overrides :func:`default_path`."""


def default_path() -> Path:
    """Where the dataset lives: ``$GLOVE_TELEOP_UC2017`` or the copy shipped in the package
    (``glove/datasets/data/uc2017/``, with its LICENSE and README)."""
    env = os.environ.get(ENV_PATH)
    if env:
        return Path(env)
    return Path(str(resources.files("glove.datasets").joinpath(SHIPPED_CSV)))


@dataclass(frozen=True, eq=False)
class UC2017Data:
    """The dataset as arrays (read-only), one row per snapshot.

    Attributes:
        user: (N,) int32 user ids.
        gesture: (N,) int16 class ids, 1–24.
        raw: (N, 22) uint8 raw sensor bytes, zeros clipped to 1.
        angles_deg: (N, 22) float64 angles from each row's per-user calibration [deg].
        calibrations: user id → the :class:`Calibration` fitted from that user's rows.
        path: the CSV file read.
        zeros_clipped: how many raw zeros were clipped to 1.
    """

    user: np.ndarray
    gesture: np.ndarray
    raw: np.ndarray
    angles_deg: np.ndarray
    calibrations: dict[int, Calibration] = field(default_factory=dict)
    path: Path = Path()
    zeros_clipped: int = 0

    def __len__(self) -> int:
        return int(self.user.shape[0])

    @property
    def users(self) -> tuple[int, ...]:
        return tuple(int(u) for u in np.unique(self.user))

    @property
    def is_gesture(self) -> np.ndarray:
        """(N,) bool: the row's class is one of :data:`GESTURE_CLASSES`."""
        return (self.gesture >= GESTURE_CLASSES.start) & (self.gesture < GESTURE_CLASSES.stop)


def fit_user_calibration(raw: np.ndarray, user: int | str = "user") -> Calibration:
    """Fit one user's calibration from their raw rows (see the module docstring for the method).

    Args:
        raw: (M, 22) raw counts of one user, M ≥ 1.
        user: the user id, stored in :attr:`Calibration.user` as ``"uc2017-user-<id>"``.
    """
    raw = np.asarray(raw, dtype=np.float64)
    if raw.ndim != 2 or raw.shape[1] != N_SENSORS or raw.shape[0] == 0:
        raise DatasetError(
            f"fit_user_calibration: expected raw rows of shape (M>=1, {N_SENSORS}), got {raw.shape}"
        )
    lo = np.percentile(raw, LOW_PERCENTILE, axis=0)
    hi = np.percentile(raw, HIGH_PERCENTILE, axis=0)
    span = hi - lo
    default = Calibration.default()
    narrow = span < MIN_RANGE_COUNTS
    gain = np.where(
        narrow,
        default.gain_deg_per_count,
        (RANGE_HI_DEG - RANGE_LO_DEG) / np.where(narrow, 1.0, span),
    )
    mid_deg = 0.5 * (RANGE_LO_DEG + RANGE_HI_DEG)
    offset = np.where(narrow, mid_deg - gain * np.median(raw, axis=0), RANGE_LO_DEG - gain * lo)
    if np.any(narrow):
        logger.info(
            "user %s: channels %s nearly constant; default gain used",
            user,
            np.flatnonzero(narrow).tolist(),
        )
    return Calibration(gain, offset, f"uc2017-user-{user}")


def _parse_int(text: str, where: str, lo: int, hi: int) -> int:
    try:
        v = int(text.strip())
    except ValueError:
        raise DatasetError(f"{where}: expected an integer {lo}–{hi}, got {text!r}") from None
    if not lo <= v <= hi:
        raise DatasetError(f"{where}: expected an integer {lo}–{hi}, got {v}")
    return v


def load_uc2017(path: str | os.PathLike | None = None) -> UC2017Data:
    """Read the UC2017 SG24 CSV and fit a calibration per user.

    Args:
        path: the CSV; :func:`default_path` when ``None``.

    Raises:
        DatasetError: the file is missing, empty, or a cell is malformed (naming file, line and
            column).
    """
    path = Path(path) if path is not None else default_path()
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except FileNotFoundError:
        raise DatasetError(
            f"{path}: no such UC2017 file (set ${ENV_PATH} or pass the path)"
        ) from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DatasetError(f"{path}: not a readable UC2017 CSV ({exc})") from None
    if not rows:
        raise DatasetError(f"{path}: empty file; expected the header line {','.join(HEADER)}")
    header = [c.strip() for c in rows[0]]
    if tuple(header) != HEADER:
        pairs = enumerate(zip(header, HEADER, strict=False))
        bad = next((i for i, (a, b) in pairs if a != b), min(len(header), len(HEADER)))
        got = header[bad] if bad < len(header) else "<missing>"
        want = HEADER[bad] if bad < len(HEADER) else "<end>"
        raise DatasetError(
            f"{path}, line 1, column {bad + 1}: header expected {want!r}, "
            f"got {got!r} (expected {','.join(HEADER)})"
        )
    body = [
        (lineno, r) for lineno, r in enumerate(rows[1:], start=2) if r and any(c.strip() for c in r)
    ]
    if not body:
        raise DatasetError(f"{path}: no data rows after the header")
    n = len(body)
    user = np.empty(n, np.int32)
    gesture = np.empty(n, np.int16)
    raw = np.empty((n, N_SENSORS), np.uint8)
    for k, (lineno, r) in enumerate(body):
        if len(r) != len(HEADER):
            raise DatasetError(
                f"{path}, line {lineno}: expected {len(HEADER)} columns, got {len(r)}"
            )
        user[k] = _parse_int(r[0], f"{path}, line {lineno}, column 1 (user)", 0, 2**31 - 1)
        gesture[k] = _parse_int(r[1], f"{path}, line {lineno}, column 2 (gesture)", 1, N_CLASSES)
        for j in range(N_SENSORS):
            raw[k, j] = _parse_int(
                r[2 + j], f"{path}, line {lineno}, column {3 + j} ({HEADER[2 + j]})", 0, RAW_MAX
            )
    zeros = int(np.count_nonzero(raw == 0))
    raw = np.maximum(raw, RAW_MIN).astype(np.uint8)
    calibrations: dict[int, Calibration] = {}
    angles = np.empty((n, N_SENSORS), np.float64)
    for u in np.unique(user):
        rows_u = user == u
        cal = fit_user_calibration(raw[rows_u], int(u))
        calibrations[int(u)] = cal
        angles[rows_u] = cal.to_degrees(raw[rows_u])
    for a in (user, gesture, raw, angles):
        a.setflags(write=False)
    logger.info(
        "%s: %d rows, users %s, %d zeros clipped to 1", path, n, sorted(calibrations), zeros
    )
    return UC2017Data(user, gesture, raw, angles, calibrations, path, zeros)


def class_names() -> tuple[str, ...]:
    """The recording class names for the 24 classes: ``"1"`` … ``"24"`` (label index = class id −
    1)."""
    return tuple(str(c) for c in range(1, N_CLASSES + 1))


def to_recording(data: UC2017Data) -> Recording:
    """The snapshots as a :class:`Recording`, one sample per row, in file order.

    The snapshots are not a stream: ``t`` is a 15 ms grid only so the file is a valid recording, and
    ``meta["kind"] == "snapshots"`` says so. Labels are the class names ``"1"``–``"24"``, every
    phase is HOLD, ``user`` is the dataset's user id, ``raw`` the (clipped) bytes. Each user's
    calibration is in ``meta["calibrations"]``; the recording's own ``calibration`` is that user's
    when there is one user, otherwise the default (the angles are already per-user calibrated)."""
    n = len(data)
    users = data.users
    calibration = data.calibrations[users[0]] if len(users) == 1 else Calibration.default()
    return Recording(
        t=np.arange(n, dtype=np.float64) * SAMPLE_PERIOD_S,
        angles=data.angles_deg,
        button=np.zeros(n, bool),
        label=data.gesture.astype(np.int16) - 1,
        phase=np.full(n, Phase.HOLD, np.uint8),
        user=data.user,
        class_names=class_names(),
        calibration=calibration,
        source="uc2017",
        period_s=SAMPLE_PERIOD_S,
        raw=data.raw,
        meta={
            "kind": "snapshots",
            "dataset": "UC2017 SG24",
            "file": str(data.path),
            "gesture_classes": [str(c) for c in GESTURE_CLASSES],
            META_NONGESTURE_CLASSES: [str(c) for c in NON_GESTURE_CLASSES],
            "calibrations": {str(u): c.to_dict() for u, c in data.calibrations.items()},
            "calibration_method": (
                f"per user: raw p{LOW_PERCENTILE:g}-p{HIGH_PERCENTILE:g} -> layout range"
            ),
            "zeros_clipped": data.zeros_clipped,
        },
    )
