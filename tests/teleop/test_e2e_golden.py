"""End-to-end golden case: the committed glove recording (tests/golden/e2e/pick_place_glove.npz) →
the demo's spotter trained from seed 0 → Table I → jogging → the TCP trajectory, compared with the
stored trace (tests/golden/e2e/pick_place_trace.npz) under teleop.control.trajectory.Tolerance
(0.1 mm TCP position, 1e-4 rad orientation; identical spotter decisions and attachment). It
fails when the spotter's training or decisions, the command map, the controller or the cell change
behaviour.

Regenerate after an intended change: ``PYTHONPATH=. .venv/bin/python scripts/regen_golden.py --e2e``
(``--new-recording`` also re-simulates the glove recording).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from glove.io.recording import load_recording
from teleop.operator.e2e import E2ETrace, replay_e2e

E2E = Path(__file__).resolve().parents[1] / "golden" / "e2e"
RECORDING = E2E / "pick_place_glove.npz"
TRACE = E2E / "pick_place_trace.npz"


@pytest.fixture(scope="module")
def replayed() -> E2ETrace:
    return replay_e2e(RECORDING)


def test_the_committed_recording_is_small_and_labelled():
    assert RECORDING.stat().st_size < 1_000_000
    rec = load_recording(RECORDING)
    assert rec.has_truth and len(rec) > 1000
    assert rec.meta["task"] == "pick-place"


def test_the_replay_reproduces_the_stored_trace(replayed):
    assert E2ETrace.load(TRACE).differences(replayed) == []


def test_the_replay_grips_and_releases_the_box(replayed):
    held = [a == "box_medium" for a in replayed.attached]
    assert any(held) and not held[-1]
    # the TCP ends above the tray (0.48, 0.30) after the retreat
    np.testing.assert_allclose(replayed.tcp_pos_m[-1][:2], [0.48, 0.30], atol=0.02)


def test_a_changed_stage_is_detected(replayed):
    moved = dataclasses.replace(replayed, tcp_pos_m=replayed.tcp_pos_m + [0.0, 0.0, 2e-4])
    assert any("TCP position" in d for d in replayed.differences(moved))
    spots = dataclasses.replace(replayed, spot_gesture=replayed.spot_gesture[:-1] + ("G3",))
    assert any("spotting differs" in d for d in replayed.differences(spots))
