"""``Calibration``: per-channel gain and offset between raw CyberGlove bytes and degrees.

``angle_deg = gain_deg_per_count * raw + offset_deg``. A CyberGlove II reports each sensor as one
byte, 1–255 (0 is the record terminator and never occurs in data).
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from glove.atomic import atomic_write
from glove.errors import CalibrationError
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG
from glove.validation import (
    DIGEST_FIELD,
    check_json_digest,
    check_text,
    json_digest,
    loads_json,
    read_regular_file,
    require_str,
)

logger = logging.getLogger(__name__)

RAW_MIN = 1
"""Smallest raw byte a sensor reports (0 ends a record)."""
RAW_MAX = 255


# One count is never more than a full turn; at 360 deg/count the 255 counts span 91 800 deg, so an
# offset beyond 1e5 deg puts every count outside any joint. A finite 1e308 gain passed the finite
# check and overflowed the angles to inf.
MAX_GAIN_DEG_PER_COUNT = 360.0
MAX_OFFSET_DEG = 1e5


def _vector(name: str, values: object) -> np.ndarray:
    try:
        arr = np.array(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise CalibrationError(
            f"calibration {name}: expected {N_SENSORS} numbers ({exc})"
        ) from None
    if arr.shape != (N_SENSORS,):
        raise CalibrationError(
            f"calibration {name}: expected {N_SENSORS} values, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise CalibrationError(f"calibration {name}[{bad}] is {arr[bad]}; values must be finite")
    bound = MAX_GAIN_DEG_PER_COUNT if name == "gain_deg_per_count" else MAX_OFFSET_DEG
    if np.any(np.abs(arr) > bound):
        bad = int(np.flatnonzero(np.abs(arr) > bound)[0])
        raise CalibrationError(
            f"calibration {name}[{bad}] is {float(arr[bad])!r}; "
            f"expected at most {bound:g} in magnitude"
        )
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Calibration:
    """Per-channel linear map raw byte → degrees.

    Attributes:
        gain_deg_per_count: (22,) degrees per raw count; never zero.
        offset_deg: (22,) angle at raw value 0 [deg].
        user: whose calibration this is (free text; ``"default"`` for the default).
    """

    gain_deg_per_count: np.ndarray
    offset_deg: np.ndarray
    user: str = "default"

    def __post_init__(self) -> None:
        gain = _vector("gain_deg_per_count", self.gain_deg_per_count)
        offset = _vector("offset_deg", self.offset_deg)
        if np.any(gain == 0):
            bad = int(np.flatnonzero(gain == 0)[0])
            raise CalibrationError(
                f"calibration gain_deg_per_count[{bad}] is 0; expected a non-zero gain"
            )
        object.__setattr__(self, "gain_deg_per_count", gain)
        object.__setattr__(self, "offset_deg", offset)
        object.__setattr__(self, "user", str(self.user))
        # a lone surrogate would be written but refused on loading
        check_text(self.user, "user", "calibration", CalibrationError, control_ok=True)

    @classmethod
    def default(cls) -> Calibration:
        """Raw 1 maps to each channel's lower range end, raw 255 to its upper one (glove.layout)."""
        gain = (RANGE_HI_DEG - RANGE_LO_DEG) / (RAW_MAX - RAW_MIN)
        return cls(gain, RANGE_LO_DEG - gain * RAW_MIN, "default")

    def to_degrees(self, raw: np.ndarray) -> np.ndarray:
        """Raw counts (..., 22) → angles (..., 22) [deg], float64."""
        raw = np.asarray(raw, dtype=np.float64)
        if raw.shape[-1:] != (N_SENSORS,):
            raise CalibrationError(
                f"expected raw values with last axis {N_SENSORS}, got shape {raw.shape}"
            )
        return raw * self.gain_deg_per_count + self.offset_deg

    def to_raw(self, angles_deg: np.ndarray) -> np.ndarray:
        """Angles (..., 22) [deg] → raw bytes (..., 22) uint8, rounded and clipped to 1–255."""
        angles_deg = np.asarray(angles_deg, dtype=np.float64)
        if angles_deg.shape[-1:] != (N_SENSORS,):
            raise CalibrationError(
                f"expected angles with last axis {N_SENSORS}, got shape {angles_deg.shape}"
            )
        raw = np.rint((angles_deg - self.offset_deg) / self.gain_deg_per_count)
        return np.clip(raw, RAW_MIN, RAW_MAX).astype(np.uint8)

    def to_dict(self) -> dict:
        return {
            "user": self.user,
            "gain_deg_per_count": [float(v) for v in self.gain_deg_per_count],
            "offset_deg": [float(v) for v in self.offset_deg],
        }

    @classmethod
    def from_dict(cls, d: object, where: str = "calibration") -> Calibration:
        if not isinstance(d, dict):
            raise CalibrationError(f"{where}: expected a JSON object, got {type(d).__name__}")
        unknown = sorted(set(d) - {"user", "gain_deg_per_count", "offset_deg", DIGEST_FIELD})
        if unknown:  # a damaged key (the digest's: the file would load unchecked) or another file
            raise CalibrationError(
                f"{where}: unknown field(s) {', '.join(map(repr, unknown))}; a calibration "
                f"holds user, gain_deg_per_count, offset_deg and {DIGEST_FIELD}"
            )
        missing = [k for k in ("gain_deg_per_count", "offset_deg") if k not in d]
        if missing:
            raise CalibrationError(f"{where}: missing field(s) {', '.join(missing)}")
        require_str(d, "user", where, CalibrationError, default="default", control_ok=True)
        try:
            return cls(d["gain_deg_per_count"], d["offset_deg"], d.get("user", "default"))
        except CalibrationError as exc:
            raise CalibrationError(f"{where}: {exc}") from None

    def save(self, path: str | os.PathLike) -> None:
        """Write as JSON, atomically (temp file + rename)."""
        path = Path(path)
        if not path.parent.is_dir():
            raise CalibrationError(f"{path}: folder {path.parent} does not exist")
        d = self.to_dict()
        d[DIGEST_FIELD] = json_digest(d)
        with atomic_write(path, "w", encoding="utf-8") as f:
            f.write(json.dumps(d, indent=2) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Calibration:
        path = Path(path)
        if not path.exists():
            raise CalibrationError(f"{path}: no such calibration file")
        data = read_regular_file(path, str(path), CalibrationError, max_bytes=2**20)
        d = loads_json(data, str(path), CalibrationError, refusal="not a JSON calibration file")
        if isinstance(d, dict) and not check_json_digest(d, str(path), CalibrationError, "file"):
            logger.warning("%s: no content digest (written before digests); loaded unchecked", path)
        return cls.from_dict(d, where=str(path))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Calibration):
            return NotImplemented
        return (
            self.user == other.user
            and bool(np.array_equal(self.gain_deg_per_count, other.gain_deg_per_count))
            and bool(np.array_equal(self.offset_deg, other.offset_deg))
        )

    __hash__ = None  # type: ignore[assignment]
