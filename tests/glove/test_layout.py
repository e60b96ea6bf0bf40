"""The CyberGlove II channel layout."""

from __future__ import annotations

import numpy as np
import pytest

from glove.layout import (
    CHANNEL_NAMES,
    CHANNELS,
    N_SENSORS,
    RANGE_HI_DEG,
    RANGE_LO_DEG,
    SAMPLE_PERIOD_S,
    channel_index,
)


def test_22_channels_in_device_order():
    assert N_SENSORS == 22 and len(CHANNELS) == 22
    assert [c.index for c in CHANNELS] == list(range(22))
    assert CHANNEL_NAMES[:4] == ("thumb_rot", "thumb_mcp", "thumb_ip", "thumb_abd")
    assert CHANNEL_NAMES[4:11] == (
        "index_mcp",
        "index_pip",
        "index_dip",
        "middle_mcp",
        "middle_pip",
        "middle_dip",
        "middle_index_abd",
    )
    assert CHANNEL_NAMES[11:19] == (
        "ring_mcp",
        "ring_pip",
        "ring_dip",
        "ring_middle_abd",
        "little_mcp",
        "little_pip",
        "little_dip",
        "little_ring_abd",
    )
    assert CHANNEL_NAMES[19:] == ("palm_arch", "wrist_pitch", "wrist_yaw")


def test_names_are_unique_and_ranges_are_sane():
    assert len(set(CHANNEL_NAMES)) == 22
    assert np.all(RANGE_LO_DEG < RANGE_HI_DEG)
    assert np.all(RANGE_HI_DEG - RANGE_LO_DEG <= 180)
    assert {c.kind for c in CHANNELS} == {"flex", "abduction", "rotation", "arch", "wrist"}
    with pytest.raises(ValueError):
        RANGE_LO_DEG[0] = 0.0  # read-only


def test_sample_period_is_15_ms():
    assert SAMPLE_PERIOD_S == 0.015


def test_channel_index_and_its_error_lists_valid_names():
    assert channel_index("wrist_yaw") == 21
    with pytest.raises(
        KeyError, match=r"unknown glove channel 'pinky'; valid names: thumb_rot, thumb_mcp"
    ):
        channel_index("pinky")
