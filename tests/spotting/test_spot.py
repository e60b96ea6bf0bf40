"""Tests of spotting/spot.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from spotting.spot import Spot


def test_spot_is_frozen_and_compares_arrays_by_value():
    a = Spot(0.015, "G1", True, "G1", np.array([0.9, 0.1]), None, None)
    b = Spot(0.015, "G1", True, "G1", np.array([0.9, 0.1]), None, None)
    assert a == b
    assert a != Spot(0.015, "G1", True, "G1", np.array([0.9, 0.2]), None, None)
    assert a != Spot(0.015, "G1", True, "G1", np.array([0.9, 0.1]), np.array([0.0]), None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.gesture = "G2"
