"""The CyberGlove II sensor layout: 22 channels in the device's order, with plausible joint ranges.

The order is the one the device reports (CyberGlove II manual; the same order as the UC2017
dataset's columns ``s01``–``s22``). Ranges are anatomical joint ranges in degrees, used for the
default calibration, for clipping simulated hands and for sanity checks; they are not a property of
the sensor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from glove.constants import SAMPLE_PERIOD_S as SAMPLE_PERIOD_S


@dataclass(frozen=True)
class Channel:
    """One glove sensor.

    Attributes:
        index: position in the record, 0-based.
        name: short identifier, e.g. ``"index_mcp"``.
        description: human-readable name.
        lo_deg: lower end of the plausible joint range [deg].
        hi_deg: upper end of the plausible joint range [deg].
        kind: ``"flex"``, ``"abduction"``, ``"rotation"``, ``"arch"`` or ``"wrist"``.
    """

    index: int
    name: str
    description: str
    lo_deg: float
    hi_deg: float
    kind: str


_SPEC: tuple[tuple[str, str, float, float, str], ...] = (
    ("thumb_rot", "thumb rotation (across the palm)", -20.0, 70.0, "rotation"),
    ("thumb_mcp", "thumb MCP flexion", -10.0, 60.0, "flex"),
    ("thumb_ip", "thumb IP flexion", -15.0, 80.0, "flex"),
    ("thumb_abd", "thumb abduction", 0.0, 70.0, "abduction"),
    ("index_mcp", "index MCP flexion", -15.0, 90.0, "flex"),
    ("index_pip", "index PIP flexion", 0.0, 110.0, "flex"),
    ("index_dip", "index DIP flexion", -5.0, 80.0, "flex"),
    ("middle_mcp", "middle MCP flexion", -15.0, 90.0, "flex"),
    ("middle_pip", "middle PIP flexion", 0.0, 110.0, "flex"),
    ("middle_dip", "middle DIP flexion", -5.0, 80.0, "flex"),
    ("middle_index_abd", "middle-index abduction", -10.0, 30.0, "abduction"),
    ("ring_mcp", "ring MCP flexion", -15.0, 90.0, "flex"),
    ("ring_pip", "ring PIP flexion", 0.0, 110.0, "flex"),
    ("ring_dip", "ring DIP flexion", -5.0, 80.0, "flex"),
    ("ring_middle_abd", "ring-middle abduction", -10.0, 25.0, "abduction"),
    ("little_mcp", "little MCP flexion", -15.0, 90.0, "flex"),
    ("little_pip", "little PIP flexion", 0.0, 110.0, "flex"),
    ("little_dip", "little DIP flexion", -5.0, 80.0, "flex"),
    ("little_ring_abd", "little-ring abduction", -10.0, 30.0, "abduction"),
    ("palm_arch", "palm arch", 0.0, 40.0, "arch"),
    ("wrist_pitch", "wrist pitch (flexion +, extension -)", -70.0, 70.0, "wrist"),
    ("wrist_yaw", "wrist yaw (ulnar +, radial -)", -25.0, 35.0, "wrist"),
)

CHANNELS: tuple[Channel, ...] = tuple(
    Channel(i, name, desc, lo, hi, kind) for i, (name, desc, lo, hi, kind) in enumerate(_SPEC)
)
"""The 22 channels, in record order."""

N_SENSORS: int = len(CHANNELS)
"""Number of joint-angle sensors of a CyberGlove II (22)."""

CHANNEL_NAMES: tuple[str, ...] = tuple(c.name for c in CHANNELS)

RANGE_LO_DEG: np.ndarray = np.array([c.lo_deg for c in CHANNELS], dtype=np.float64)
RANGE_HI_DEG: np.ndarray = np.array([c.hi_deg for c in CHANNELS], dtype=np.float64)
RANGE_LO_DEG.setflags(write=False)
RANGE_HI_DEG.setflags(write=False)


def channel_index(name: str) -> int:
    """Index of the channel called ``name``.

    Raises:
        KeyError: naming the valid channel names.
    """
    try:
        return CHANNEL_NAMES.index(name)
    except ValueError:
        raise KeyError(
            f"unknown glove channel {name!r}; valid names: {', '.join(CHANNEL_NAMES)}"
        ) from None
