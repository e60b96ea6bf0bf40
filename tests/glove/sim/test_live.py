"""The simulated glove online: the same seed and the same show() calls give the same stream; ground
truth follows the hand (TRANSITION while moving, HOLD with the class once there, REST at rest)."""

from __future__ import annotations

import numpy as np
import pytest

from glove.errors import GloveValueError
from glove.io.recording import Phase
from glove.sim.live import LiveGlove
from glove.sim.simulated import population


def _run(seed: int) -> LiveGlove:
    g = LiveGlove(population([1], seed=0)[0], seed=seed)
    for _ in range(20):
        g.next_sample()
    g.show("G2", True)
    for _ in range(120):
        g.next_sample()
    return g


def test_the_same_seed_gives_the_same_stream():
    a, b = _run(3).recording(), _run(3).recording()
    np.testing.assert_array_equal(a.raw, b.raw)
    assert not np.array_equal(a.raw, _run(4).recording().raw)


def test_truth_follows_the_hand():
    g = _run(3)
    rec = g.recording()
    phases = [Phase(int(p)) for p in rec.phase]
    assert phases[0] is Phase.REST
    assert phases[25] is Phase.TRANSITION
    assert phases[-1] is Phase.HOLD and rec.label_of(len(rec) - 1) == "G2"
    assert rec.button[-1] and not rec.button[0]
    assert np.all(np.diff(rec.t) > 0.5 * 0.015)


def test_a_held_gesture_reads_near_its_offline_shape():
    g = _run(3)
    rec = g.recording()
    user = population([1], seed=0)[0]
    shape = user.reading_deg(user.posture_deg("G2"))
    assert np.median(np.abs(rec.angles[-1] - shape)) < 6.0


def test_an_unknown_gesture_is_rejected():
    g = LiveGlove(population([1], seed=0)[0], seed=0)
    with pytest.raises(GloveValueError, match="G1..G30"):
        g.show("G99")
