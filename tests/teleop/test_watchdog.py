"""The session's watchdog and fault stops: a gap, a failing source, Ctrl-C, a silent live glove."""

from __future__ import annotations

import time

import numpy as np
import pytest

from glove.layout import N_SENSORS, SAMPLE_PERIOD_S
from glove.sample import GloveSample
from glove.source import GloveSource
from spotting.spot import Spot
from teleop.commands.command_map import CommandMap
from teleop.control.controller import JogController
from teleop.control.status import JogStatus
from teleop.session import COMMAND_TIMEOUT_S, EndReason, Session, SessionConfig
from teleop.sim.cell import Cell

HOLD_S = 0.9  # long enough to reach the 0.10 m/s jog speed (0.5 s ramp)


class Samples(GloveSource):
    """Samples at the given times; optionally a fault after the last: sleep, then raise."""

    def __init__(self, times, *, then_sleep_s=0.0, then_raise=None):
        super().__init__()
        self.times = list(times)
        self.then_sleep_s = then_sleep_s
        self.then_raise = then_raise
        self._i = 0

    def _next_sample(self):
        if self._i >= len(self.times):
            time.sleep(self.then_sleep_s)
            if self.then_raise is not None:
                raise self.then_raise
            raise StopIteration
        self._i += 1
        return GloveSample(self.times[self._i - 1], np.zeros(N_SENSORS), True)


class Jog:
    """Spots G2 on every sample (with the button: X+ in Table I)."""

    gesture_classes = ("G2",)
    nongesture_classes = ()

    def reset(self):
        pass

    def push(self, sample):
        return Spot(sample.t, "G2", False, "G2", np.zeros(1))


def _held(n=60):
    """Sample times of a jog held ``n`` samples (60: 0.9 s)."""
    return [i * SAMPLE_PERIOD_S for i in range(n)]


def _session(source, **config):
    cell = Cell()
    ctrl = JogController(cell)
    return Session(source, Jog(), CommandMap.paper(), ctrl, cell, config=SessionConfig(**config))


def _assert_halt_within_targets(result):
    h = result.halt
    assert h is not None
    assert h["fault_s"] - h["last_sample_s"] <= 0.030 + 1e-9  # no new motion after 30 ms
    assert h["stop_s"] - h["last_sample_s"] <= 0.100 + 1e-9  # the TCP goes no further
    assert h["travel_m"] <= 0.005
    assert h["settle_s"] - h["last_sample_s"] <= 0.150  # within 0.2 mm of rest (servo rebound)


def test_a_replay_gap_of_1e7_s_stops_the_arm_at_once_and_never_runs_the_gap():
    times = _held() + [_held()[-1] + 1e7]
    result = _session(Samples(times)).run()  # sim_s below shows the gap was never simulated
    assert result.ended_by == EndReason.GLOVE_TIMEOUT.value
    assert result.samples == len(times) - 1 and result.sim_s < HOLD_S + 0.6
    assert "no glove sample for 0.025 s after sample 59" in result.error
    assert "GLOVE_TIMEOUT" in result.statuses_seen
    _assert_halt_within_targets(result)


def test_the_watchdog_trips_on_the_first_tick_25_ms_after_the_last_sample():
    # last sample at 0.870 s: the trip tick would start at 0.90 s, when one lost record's
    # successor arrives, so it does not trip; after 0.885 s the trip tick starts at 0.91 s, before
    # the successor at 0.915 s: one lost record trips it in this phase of the tick grid
    times = _held(59)
    one_lost = times + [times[-1] + 2 * SAMPLE_PERIOD_S]
    assert _session(Samples(one_lost)).run().ended_by == EndReason.END.value
    times = _held(60)
    one_lost = times + [times[-1] + 2 * SAMPLE_PERIOD_S]
    result = _session(Samples(one_lost)).run()
    assert result.ended_by == EndReason.GLOVE_TIMEOUT.value
    assert result.halt["fault_s"] == pytest.approx(0.91)


def test_a_source_that_raises_stops_the_arm_and_the_session_ends_with_its_message():
    result = _session(Samples(_held(), then_raise=OSError("cable pulled"))).run()
    assert result.ended_by == EndReason.GLOVE_LOST.value and result.error == "cable pulled"
    assert result.status_ticks["GLOVE_LOST"] >= 1
    _assert_halt_within_targets(result)


def test_ctrl_c_brakes_the_arm_before_the_session_ends():
    result = _session(Samples(_held(), then_raise=KeyboardInterrupt())).run()
    assert result.interrupted and result.ended_by == "interrupted"
    assert result.statuses_seen[-1] == "INTERRUPTED"
    assert result.halt["travel_m"] <= 0.005


def test_a_silent_live_glove_trips_the_watchdog_on_the_wall_clock():
    """The loop keeps ticking while the source blocks: the stop comes 25 ms after the last sample,
    long before the source's own 0.5 s."""
    times = _held()

    class Paced(Samples):
        t_start = None

        def _next_sample(self):  # one sample per 15 ms of wall time, then silence
            if self.t_start is None:
                self.t_start = time.monotonic()
            if self._i < len(self.times):
                time.sleep(max(0.0, self.t_start + self.times[self._i] - time.monotonic()))
            return super()._next_sample()

    src = Paced(times, then_sleep_s=0.5, then_raise=OSError("too late"))
    t0 = time.monotonic()
    result = _session(src, live=True).run()
    assert time.monotonic() - t0 < HOLD_S + 0.45  # ended before the source's error
    assert result.ended_by == EndReason.GLOVE_TIMEOUT.value
    assert result.samples == len(times)
    assert COMMAND_TIMEOUT_S - 0.002 <= result.halt["wall_latency_s"] < 0.1
    _assert_halt_within_targets(result)


class _ScriptedFeed:
    """A stand-in for GloveFeed on a fake wall clock: every sample arrives on time (15 ms apart)
    except sample ``late_index``, which the reader thread could queue only ``late_s`` after it was
    due (a starved thread); ``get`` advances the clock as a real wait would."""

    def __init__(self, clock, times, late_index, late_s, *, speed=1.0, stall_s=0.0):
        from teleop.session.feed import FeedEnd, FeedItem

        self.clock, self.FeedItem, self.end = clock, FeedItem, FeedEnd.END
        t0 = clock.now
        arrive = [t0 + t / speed for t in times]  # speed 2: a glove twice as fast as its period
        arrive[late_index:] = [a + late_s for a in arrive[late_index:]]
        # stall_s: the reader queued nothing for the first stall_s, then the backlog at once
        arrive = [max(a, t0 + stall_s) for a in arrive]
        self.items = [
            (a, GloveSample(t, np.zeros(N_SENSORS), True))
            for a, t in zip(arrive, times, strict=True)
        ]
        self.items.append((arrive[-1] + 0.001, self.end))
        self.waits: list[float | None] = []

    def get(self, timeout_s):
        self.waits.append(timeout_s)
        at, value = self.items[0]
        if timeout_s is not None and at > self.clock.now + max(0.0, timeout_s):
            self.clock.now += max(0.0, timeout_s)
            return None
        self.clock.now = max(self.clock.now, at)
        self.items.pop(0)
        return self.FeedItem(self.clock.now, value)

    def pending_error(self, wait_s=0.0):
        return None


@pytest.mark.parametrize(
    ("late_s", "ends_by"),
    [(0.012, "end"), (0.040, "glove_timeout")],
    ids=["12 ms late: taken in the grace", "40 ms late: the watchdog stops"],
)
def test_the_watchdog_gives_a_starved_reader_a_grace_before_it_stops(monkeypatch, late_s, ends_by):
    """A sample due 15 ms after the last whose reader thread is 12 ms late arrives 27 ms after it:
    past the trip point (the tick at 30 ms, due at 25-35 ms), within the 5 ms grace, so the session
    goes on; 40 ms late is a real silence."""
    import teleop.session.session as session_mod

    class Clock:
        now = 1000.0

    clock = Clock()
    times = _held(40)
    feeds = []

    def fake_feed(source):
        feeds.append(_ScriptedFeed(clock, times, late_index=20, late_s=late_s))
        return feeds[-1]

    monkeypatch.setattr(session_mod, "GloveFeed", fake_feed)
    monkeypatch.setattr(session_mod.time, "monotonic", lambda: clock.now)
    result = _session(Samples([]), live=True).run()
    assert result.ended_by == ends_by, result.error
    assert session_mod.WATCHDOG_GRACE_S in feeds[0].waits  # the grace was asked for
    if ends_by == "end":
        assert result.samples == len(times) and "GLOVE_TIMEOUT" not in result.statuses_seen
    else:
        assert result.samples == 20 and result.statuses_seen[-1] == "GLOVE_TIMEOUT"


def test_a_live_session_shortens_the_thread_switch_interval_and_restores_it():
    import sys

    before = sys.getswitchinterval()
    seen = []

    class Watch(Samples):
        def _next_sample(self):
            seen.append(sys.getswitchinterval())
            return super()._next_sample()

    _session(Watch(_held(5)), live=True).run()
    assert seen and max(seen) <= 0.001 + 1e-12
    assert sys.getswitchinterval() == before


def test_an_exception_in_a_stage_propagates_after_the_stop_with_the_result_kept():
    class Broken(Jog):
        n = 0

        def push(self, sample):
            self.n += 1
            if self.n == 30:
                raise RuntimeError("spotter bug")
            return super().push(sample)

    cell = Cell()
    session = Session(Samples(_held()), Broken(), CommandMap.paper(), JogController(cell), cell)
    with pytest.raises(RuntimeError, match="spotter bug"):
        session.run()
    assert session.result is not None and session.result.ended_by == "error"
    assert session.result.error == "RuntimeError: spotter bug" and session.result.samples == 29
    assert session.result.statuses_seen[-1] == JogStatus.INTERRUPTED.name


def test_commands_after_a_fault_stop_are_ignored():
    cell = Cell()
    ctrl = JogController(cell)
    ctrl.fault_stop(JogStatus.GLOVE_LOST)
    from teleop.commands.command import Command

    ctrl.command(Command.X_PLUS, 0.0)
    for _ in range(20):
        ctrl.step(0.01)
    assert not ctrl.moving and ctrl.status is JogStatus.GLOVE_LOST
    with pytest.raises(Exception, match="fault_stop: expected one of"):
        ctrl.fault_stop(JogStatus.FENCE)


class Scripted:
    """Spots by sample time: ``[(until_s, gesture), ...]`` (the last gesture after the last)."""

    gesture_classes = ("G1", "G2")
    nongesture_classes = ()

    def __init__(self, plan):
        self.plan = plan

    def reset(self):
        pass

    def push(self, sample):
        g = next((g for until, g in self.plan if sample.t < until), self.plan[-1][1])
        return Spot(sample.t, g, False, g, np.zeros(2))


def _times(t0, t1):
    return [t0 + i * SAMPLE_PERIOD_S for i in range(round((t1 - t0) / SAMPLE_PERIOD_S))]


def _resumable(times, plan, **config):
    cell = Cell()
    ctrl = JogController(cell)
    cfg = SessionConfig(**config)
    return Session(Samples(times), Scripted(plan), CommandMap.paper(), ctrl, cell, config=cfg)


# X+ (G2 with the button) for 0.9 s, the glove silent 0.5 s, then STOP (G1) 0.8 s, then X+ again
GAP_PLAN = [(0.9, "G2"), (2.2, "G1"), (9.0, "G2")]
GAP_TIMES = _times(0.0, 0.9) + _times(1.4, 3.1)


def test_without_resume_a_silence_ends_the_session_as_before():
    result = _resumable(GAP_TIMES, GAP_PLAN).run()
    assert result.ended_by == EndReason.GLOVE_TIMEOUT.value and result.glove_losses == []
    assert result.samples == len(_times(0.0, 0.9))


def test_after_a_silence_the_glove_back_and_stop_held_resume_the_session():
    session = _resumable(GAP_TIMES, GAP_PLAN, resume_within_s=5.0)
    result = session.run()
    assert result.ended_by == EndReason.END.value and result.samples == len(GAP_TIMES)
    (loss,) = result.glove_losses
    assert loss["stopped_s"] == pytest.approx(0.9 + 0.02, abs=0.011)  # the watchdog's trip tick
    assert loss["resumed_s"] == pytest.approx(1.4 + 0.5, abs=SAMPLE_PERIOD_S + 1e-9)  # STOP 0.5 s
    trace = session.loop.trace()
    assert "GLOVE_TIMEOUT" in result.statuses_seen
    x = trace.tcp_pos_m[:, 0]
    before = x[trace.t_s <= loss["resumed_s"]]
    after = x[trace.t_s > loss["resumed_s"] + 0.05]
    # braked while waiting (the STOP held moved nothing), then X+ jogged on from where it stopped
    waiting = x[(trace.t_s > loss["stopped_s"] + 0.2) & (trace.t_s <= loss["resumed_s"])]
    assert np.ptp(waiting) < 1e-4
    assert after.max() - before.max() > 0.05  # 1.2 s more of X+ after the resume
    assert trace.status[-1] is JogStatus.OK  # the fault was cleared


def test_no_stop_held_within_the_give_up_time_ends_the_session_braked():
    plan = [(0.9, "G2"), (9.0, "G2")]  # the glove comes back, but the hand goes on with X+
    session = _resumable(GAP_TIMES, plan, resume_within_s=1.0)
    result = session.run()
    assert result.ended_by == EndReason.GLOVE_TIMEOUT.value
    (loss,) = result.glove_losses
    assert loss["resumed_s"] is None and "no held STOP from the glove within 1 s" in result.error
    trace = session.loop.trace()
    x = trace.tcp_pos_m[:, 0]
    assert np.ptp(x[trace.t_s > loss["stopped_s"] + 0.2]) < 1e-4  # X+ never moved it again
    assert result.sim_s == pytest.approx(loss["stopped_s"] + 1.0, abs=0.011)


def test_resume_settings_are_checked():
    from teleop.session import SessionError

    with pytest.raises(SessionError, match="resume_within_s: expected a finite number"):
        SessionConfig(resume_within_s=0.0)
    with pytest.raises(SessionError, match="resume_hold_s: expected a finite number"):
        SessionConfig(resume_hold_s=-1.0)


class Paused(GloveSource):
    """A live glove on its own device clock (``t`` counts records, as a CyberGlove's does): it
    goes silent ``pause_s`` of wall time after record ``at``, and its clock does not count it."""

    live = True

    def __init__(self, n, at, pause_s):
        super().__init__()
        self.n, self.at, self.pause_s, self._i = n, at, pause_s, 0
        self._next_wall = None

    def _next_sample(self):
        if self._i >= self.n:
            raise StopIteration
        now = time.monotonic()
        if self._next_wall is None:
            self._next_wall = now
        if self._i == self.at:
            self._next_wall += self.pause_s
        time.sleep(max(0.0, self._next_wall - now))
        self._next_wall += SAMPLE_PERIOD_S
        self._i += 1
        return GloveSample((self._i - 1) * SAMPLE_PERIOD_S, np.zeros(N_SENSORS), True)


def test_a_live_glove_that_pauses_resumes_on_a_held_stop_its_clock_moved_on():
    """The wall clock paces it: a 0.3 s pause after 0.9 s of X+, then STOP for 0.8 s on the
    glove's own clock, X+ 0.45 s, STOP to the end (so a spurious trip of a loaded machine, if one
    comes, is resumed from too). Asserted: what happened, never how long it took."""
    n = round(3.0 / SAMPLE_PERIOD_S)
    plan = [(0.9, "G2"), (1.7, "G1"), (2.15, "G2"), (9.0, "G1")]
    cell = Cell()
    ctrl = JogController(cell)
    cfg = SessionConfig(resume_within_s=5.0)
    glove = Paused(n, 60, 0.3)
    session = Session(glove, Scripted(plan), CommandMap.paper(), ctrl, cell, config=cfg)
    result = session.run()
    assert result.ended_by == EndReason.END.value and result.samples == n
    assert result.glove_losses and all(g["resumed_s"] is not None for g in result.glove_losses)
    # the session clock went on through the pause: the samples after it are not behind the loop
    assert result.sim_s >= 3.0 + 0.3 - 0.1


def _scripted_session(monkeypatch, times, **feed):
    import teleop.session.session as session_mod

    class Clock:
        now = 1000.0

    clock = Clock()
    monkeypatch.setattr(
        session_mod, "GloveFeed", lambda source: _ScriptedFeed(clock, times, 0, 0.0, **feed)
    )
    monkeypatch.setattr(session_mod.time, "monotonic", lambda: clock.now)
    return _session(Samples([]), live=True).run()


def test_a_live_glove_twice_as_fast_as_its_period_is_refused_and_the_arm_stops(monkeypatch):
    """Its records come every 7.5 ms of wall time, stamped 15 ms apart: the session would run at
    2x real time. Refused early in the second window of session time (2.5 s, 1.25 s of wall)."""
    result = _scripted_session(monkeypatch, _held(400), speed=2.0)
    assert result.ended_by == EndReason.GLOVE_LOST.value
    assert "faster than its period" in result.error and "2.00x" in result.error
    assert 2.4 <= result.samples * SAMPLE_PERIOD_S <= 2.6


def test_the_refusal_stops_a_jogging_arm_as_a_lost_glove_does(monkeypatch):
    """With a 0.5 s window the refusal comes mid-jog (before the X+ jog meets the workspace's
    edge): the halt is the fault stop's, within its targets."""
    import teleop.session.session as session_mod
    from teleop.session.rate_guard import GloveRateGuard

    monkeypatch.setattr(session_mod, "GloveRateGuard", lambda: GloveRateGuard(0.5, 0.1))
    result = _scripted_session(monkeypatch, _held(400), speed=2.0)
    assert result.ended_by == EndReason.GLOVE_LOST.value and result.samples < 60
    assert result.statuses_seen[-1] == "GLOVE_LOST"
    _assert_halt_within_targets(result)


@pytest.mark.parametrize(
    "feed",
    [{"speed": 1.0}, {"speed": 1.1}, {"stall_s": 1.2}, {"stall_s": 1.2, "speed": 1.05}],
    ids=["on time", "10 % fast", "a 1.2 s stall, then the backlog", "stall and 5 % fast"],
)
def test_a_live_glove_at_its_period_is_never_refused_whatever_its_latency(monkeypatch, feed):
    """The reader starved for 1.2 s at the start, then everything at once: the clocks' offsets
    jump, but no window gains more than the slack on the one before."""
    result = _scripted_session(monkeypatch, _held(400), **feed)
    assert result.ended_by == "end", result.error
    assert result.samples == 400
