"""ReplaySource: the file's samples in order, as fast as possible or paced; truth alongside."""

from __future__ import annotations

import time

import numpy as np
import pytest

from glove.errors import GloveValueError, RecordingError
from glove.io.csv_io import save_csv
from glove.io.recording import Phase
from glove.io.replay import ReplaySource
from glove.source import SourceClosedError
from tests.support.glove_fixtures import simple_recording


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.sleeps: list[float] = []

    def __call__(self):
        return self.now

    def sleep(self, dt):
        self.sleeps.append(dt)
        self.now += dt


def test_yields_every_sample_of_the_file_exactly(tmp_path):
    rec = simple_recording(40)
    path = rec.save(tmp_path / "r.npz")
    with ReplaySource(path) as src:
        got = list(src)
    assert got == list(rec.samples())
    assert src.closed


def test_reads_csv_too(tmp_path):
    rec = simple_recording(10)
    with ReplaySource(save_csv(rec, tmp_path / "r.csv")) as src:
        assert list(src) == list(rec.samples())


def test_index_label_and_phase_follow_the_current_sample():
    rec = simple_recording(30)
    src = ReplaySource(rec)
    assert src.index == -1 and src.label is None and src.phase == Phase.UNKNOWN
    for i, _ in enumerate(src):
        assert src.index == i
        assert src.label == rec.label_of(i)
        assert src.phase == Phase(int(rec.phase[i]))
    assert src.recording is rec and len(src) == 30 and src.period_s == rec.period_s


@pytest.mark.parametrize("speed", [1.0, 4.0, 0.5])
def test_paced_replay_sleeps_until_each_timestamp_divided_by_speed(speed):
    rec = simple_recording(20)
    clock = FakeClock()
    src = ReplaySource(rec, speed=speed, clock=clock, sleep=clock.sleep)
    start = clock.now
    for s in src:
        assert clock.now == pytest.approx(start + s.t / speed)
    assert sum(clock.sleeps) == pytest.approx(rec.t[-1] / speed)


def test_paced_replay_does_not_sleep_when_the_consumer_is_late():
    rec = simple_recording(5)
    clock = FakeClock()
    src = ReplaySource(rec, speed=1.0, clock=clock, sleep=clock.sleep)
    next(src)
    clock.now += 10.0  # the consumer stalled for 10 s
    list(src)
    assert clock.sleeps == []


def test_real_time_replay_takes_the_recording_duration():
    rec = simple_recording(14)  # 13 periods = 0.195 s
    t0 = time.monotonic()
    list(ReplaySource(rec, speed=1.0))
    assert time.monotonic() - t0 >= 0.19


def test_unpaced_replay_never_sleeps():
    rec = simple_recording(2000)  # 30 s of glove time
    clock = FakeClock()
    assert len(list(ReplaySource(rec, clock=clock, sleep=clock.sleep))) == 2000
    assert clock.sleeps == []


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "fast"])
def test_bad_speed_is_refused(bad):
    with pytest.raises(GloveValueError, match="replay speed must be a positive"):
        ReplaySource(simple_recording(3), speed=bad)


def test_bad_file_is_a_recording_error(tmp_path):
    with pytest.raises(RecordingError, match="no such recording file"):
        ReplaySource(tmp_path / "none.npz")


def test_after_close_iteration_raises():
    src = ReplaySource(simple_recording(5))
    next(src)
    src.close()
    src.close()
    with pytest.raises(SourceClosedError, match="ReplaySource is closed"):
        next(src)


def test_angles_are_read_only():
    s = next(ReplaySource(simple_recording(3)))
    with pytest.raises(ValueError):
        s.angles[0] = 1.0
    assert isinstance(s.angles, np.ndarray)
