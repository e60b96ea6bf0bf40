"""The end-to-end session: glove source → spotter → command map → control loop → recorder.

The glove's sample clock drives everything (docs/architecture.md, the data path). Session time ``s``
is the sample's ``t`` minus the first sample's ``t``. The :class:`~teleop.control.loop.ControlLoop`
ticks every ``control_period_s`` (100 Hz); tick ``k`` starts at ``s = k * control_period_s``. When a
sample arrives at ``s``, every tick that starts before ``s`` runs first, then the sample is spotted
and its command handed to the loop, so the tick starting at ``s`` sees it (the interleaving of
:func:`teleop.control.script_runner.run_script`). After the last sample (or at ``duration_s``) the
ticks up to the end time run. Nothing waits on the wall clock: a replay or simulated glove runs as
fast as the CPU allows, a serial glove at its own pace (its iterator blocks until the next record).

Every sample's spot command goes to the controller — ``NONE`` included, which the jogging controller
ignores (nothing spotted is not an arrival, so hold-to-jog times out); repeats of a one-shot command
fire once per arrival run, and VACUUM_ON/OFF reach the cell's suction through the controller.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from collections.abc import Callable, Sequence

from glove.sample import GloveSample
from glove.source import GloveSource
from teleop.commands.button_latch import ButtonLatch
from teleop.commands.command import Command
from teleop.commands.command_map import CommandMap
from teleop.control.loop import TIME_EPS_S, ControlLoop, TickListener
from teleop.control.protocols import Controller, RobotCell
from teleop.control.status import JogStatus
from teleop.session.config import (
    LIVE_SWITCH_INTERVAL_S,
    WATCHDOG_GRACE_S,
    EndReason,
    SessionConfig,
    SessionError,
)
from teleop.session.feed import FeedEnd, GloveFeed
from teleop.session.protocols import GestureSpotter, SessionRecorder
from teleop.session.rate_guard import GloveRateGuard
from teleop.session.result import SessionResult, halt_figures

__all__ = ["Session"]

log = logging.getLogger(__name__)


class Session:
    """Wires one glove source, spotter, command map, controller and cell (and a recorder).

    Args:
        source: the glove stream (serial, replay or simulated); closed by the caller.
        spotter: e.g. a :class:`spotting.spotter.Spotter`; reset at the start of :meth:`run`.
        command_map: (gesture, button) → command; must know every gesture class of the spotter.
        controller: e.g. a :class:`teleop.control.controller.JogController` driving ``cell``.
        cell: e.g. the :class:`teleop.sim.cell.Cell`.
        recorder: e.g. a :class:`teleop.recording.recorder.Recorder`, or None.
        config: the clock settings.
        listeners: called after every control tick with its
            :class:`~teleop.control.loop.TickState`, in order (``Session.loop.add_listener``).

    Attributes:
        loop: the control loop; add listeners to it (:meth:`ControlLoop.add_listener`) before
            :meth:`run` to watch every tick.

    Raises:
        CommandError: the command map lacks some of the spotter's gesture classes (named).
        ControlError: the control period is not a whole number of physics steps.
    """

    def __init__(
        self,
        source: GloveSource,
        spotter: GestureSpotter,
        command_map: CommandMap,
        controller: Controller,
        cell: RobotCell,
        recorder: SessionRecorder | None = None,
        config: SessionConfig | None = None,
        listeners: Sequence[TickListener] = (),
    ) -> None:
        self.source = source
        self.spotter = spotter
        self.command_map = command_map
        self.controller = controller
        self.cell = cell
        self.recorder = recorder
        self.config = config if config is not None else SessionConfig()
        command_map.check_gestures(spotter.gesture_classes)
        self.loop = ControlLoop(
            controller, cell, recorder=recorder, control_period_s=self.config.control_period_s
        )
        for listener in listeners:
            self.loop.add_listener(listener)
        self._ran = False
        self.result: SessionResult | None = None
        """The result of :meth:`run`, also when it raised (then ``ended_by`` is ``error``)."""

    def run(
        self,
        duration_s: float | None = None,
        progress: Callable[[int, int | None], None] | None = None,
    ) -> SessionResult:
        """Run until the source ends or fails, the watchdog trips, ``duration_s``, or Ctrl-C.

        A session runs once (its loop's clock and trace carry on otherwise). A source that raises
        or goes silent for longer than the command timeout, and Ctrl-C, brake the arm to a stop on
        its path (a fault stop) before the session ends; the result says how it ended. Any other
        exception propagates after the same stop, with :attr:`result` set. A normal ending (the
        source's end, ``duration_s``) sends STOP and runs the ticks until the arm is at rest
        (:attr:`SessionConfig.rest_max_s`), so no session ends with the arm moving.

        Args:
            duration_s: stop at this session time [s] (samples at or after it are not read; the
                arm then comes to rest).
            progress: called with (samples done, total samples or None) after each sample.
        """
        if duration_s is not None:
            if isinstance(duration_s, bool) or not math.isfinite(duration_s) or duration_s <= 0:
                raise SessionError(
                    f"Session.run: duration_s must be a finite number > 0, got {duration_s!r}"
                )
            duration_s = float(duration_s)
        if self._ran:
            raise SessionError("Session.run: a session runs once; build a new one to run again")
        self._ran = True
        run = _Run(self, duration_s, progress)
        try:
            if self._live():
                run.live()
            else:
                run.replay()
            if run.ended_by in (EndReason.END, EndReason.DURATION):
                # every normal ending leaves the arm at rest, a latched jog or a cut one included
                self.loop.come_to_rest(max_s=self.config.rest_max_s)
        except KeyboardInterrupt:
            log.info("session interrupted after %d samples", run.n)
            run.ended_by = EndReason.INTERRUPTED
            run.stop(JogStatus.INTERRUPTED)
        except BaseException as exc:
            run.ended_by = EndReason.ERROR
            run.error = f"{type(exc).__name__}: {exc}"
            try:
                run.stop(JogStatus.INTERRUPTED)
            except Exception:  # noqa: BLE001 - the stage that failed may be the controller
                log.exception("fault stop after %s failed", type(exc).__name__)
            self.result = run.result()
            raise
        self.result = run.result()
        return self.result

    def _live(self) -> bool:
        if self.config.live is not None:
            return self.config.live
        return bool(getattr(self.source, "live", False))


class _Run:
    """The state of one :meth:`Session.run`: counters, the watchdog, and the two ways to run."""

    def __init__(
        self,
        session: Session,
        duration_s: float | None,
        progress: Callable[[int, int | None], None] | None,
    ) -> None:
        self.session = session
        self.loop = session.loop
        self.duration_s = duration_s
        self.progress = progress
        self.timeout_s = session.config.command_timeout_s
        self.wall0 = time.perf_counter()
        try:
            self.total: int | None = len(session.source)  # type: ignore[arg-type]
        except TypeError:
            self.total = None
        session.spotter.reset()
        self.net1_names = list(session.spotter.gesture_classes)
        self.net2_names = list(session.spotter.nongesture_classes) or None
        self.cmd_samples: dict[str, int] = {}
        self.cmd_runs: dict[str, int] = {}
        self.spots: list[tuple[float, str | None]] = []
        self.t_first: float | None = None
        self.s_prev = -math.inf
        self.n = 0
        self.last_cmd: Command | None = None
        self.last_gesture: str | None = None
        self.latch = ButtonLatch(session.command_map)
        self.ended_by = EndReason.END
        self.error: str | None = None
        self.halt: dict[str, float | None] | None = None
        self.wall_last: float | None = None
        self.rate_guard = GloveRateGuard()
        """A live glove faster than its period is refused (GLOVE_LOST)."""
        self.resume_within_s = session.config.resume_within_s
        self.waiting_since: float | None = None
        """Session time of the fault stop the session is waiting to resume from, else None."""
        self.stop_held_from: float | None = None
        self.glove_losses: list[dict] = []

    # -- one sample ------------------------------------------------------------------------------
    def session_time(self, t: float) -> float:
        """The sample's session time; checks the clock."""
        if self.t_first is None:
            self.t_first = float(t)
        s = float(t) - self.t_first
        if not math.isfinite(s) or s < self.s_prev:
            raise SessionError(
                f"glove sample {self.n}: time {t!r} s is before the previous sample's "
                f"{self.s_prev + self.t_first!r} s; expected a non-decreasing sample clock"
            )
        return s

    def trip_tick_s(self) -> float:
        """The start of the first tick the watchdog stops (timeout after the last sample)."""
        dt = self.loop.control_period_s
        return math.ceil((self.s_prev + self.timeout_s - TIME_EPS_S) / dt) * dt

    def take(self, sample: GloveSample, s: float) -> None:
        """Spot ``sample`` (at session time ``s``), hand its command over, count it."""
        ses, loop = self.session, self.loop
        self.s_prev = s
        loop.run_until(s)
        spot = ses.spotter.push(sample)
        cmd = self.latch.command(spot.gesture, sample.button)
        rec = ses.recorder
        if rec is not None:
            rec.log_glove(s, self.n, sample.angles, sample.button)
            rec.log_spot(s, spot, net1_names=self.net1_names, net2_names=self.net2_names)
        loop.command(cmd, s)
        label = cmd.label
        self.cmd_samples[label] = self.cmd_samples.get(label, 0) + 1
        if cmd is not self.last_cmd:
            self.cmd_runs[label] = self.cmd_runs.get(label, 0) + 1
        if spot.gesture != self.last_gesture or self.n == 0:
            self.spots.append((s, spot.gesture))
            self.last_gesture = spot.gesture
        self.last_cmd = cmd
        self.n += 1
        if self.progress is not None:
            self.progress(self.n, self.total)

    def finish(self) -> None:
        """The source ended: run the tail after the last sample."""
        end_s = self.s_prev + self.session.config.tail_s if self.n else 0.0
        if self.duration_s is not None:
            end_s = min(end_s, self.duration_s)
        self.loop.run_until(end_s)

    def stop(self, why: JogStatus, *, wall_s: float | None = None) -> None:
        """A fault stop now; records its figures against the last sample."""
        loop = self.loop
        fault_s = loop.s
        loop.fault_stop(why, max_s=self.session.config.max_stop_s)
        if self.n:
            self.halt = halt_figures(loop.trace(), self.s_prev, fault_s)
            self.halt["wall_latency_s"] = (
                None if wall_s is None or self.wall_last is None else wall_s - self.wall_last
            )

    # -- a replay or simulated source: the sample clock alone -------------------------------------
    def replay(self) -> None:
        it = iter(self.session.source)
        while True:
            try:
                sample = next(it)
            except StopIteration:
                break
            except KeyboardInterrupt:
                raise
            except Exception as exc:  # noqa: BLE001 - any source failure stops the arm
                self.lost(exc)
                return
            s = self.resync(self.session_time(sample.t))
            waiting = self.waiting_since is not None
            if self.duration_s is not None and s >= self.duration_s - TIME_EPS_S:
                if waiting and self.gave_up(self.duration_s):
                    return
                if not waiting and self.n and self.trip_tick_s() < self.duration_s - TIME_EPS_S:
                    if self.timed_out(s) or self.gave_up(self.duration_s):
                        return
                if self.waiting_since is None:
                    self.ended_by = EndReason.DURATION
                self.loop.run_until(self.duration_s)
                return
            if not waiting and self.n and self.trip_tick_s() < s - TIME_EPS_S:
                if self.timed_out(s):
                    return
            if self.gave_up(s):
                return
            self.take(sample, s)
            self.check_resume(s)
        if self.waiting_since is None:
            self.finish()

    def timed_out(self, s_next: float | None, *, wall_s: float | None = None) -> bool:
        """The watchdog: no sample since ``s_prev``; stop at the tick it trips on. Whether the
        session ends (it waits for the glove instead when it may resume)."""
        self.loop.run_until(self.trip_tick_s())
        gap = "" if s_next is None else f" (the next came {s_next - self.s_prev:.3f} s after it)"
        self.error = (
            f"no glove sample for {self.timeout_s:g} s after sample {self.n - 1} "
            f"at {self.s_prev:.3f} s{gap}"
        )
        log.warning("watchdog: %s; stopping the arm", self.error)
        self.ended_by = EndReason.GLOVE_TIMEOUT
        fault_s = self.loop.s
        self.stop(JogStatus.GLOVE_TIMEOUT, wall_s=wall_s)
        if self.resume_within_s is None:
            return True
        self.waiting_since = fault_s
        self.stop_held_from = None
        self.glove_losses.append({"stopped_s": fault_s, "resumed_s": None, "error": self.error})
        log.warning(
            "waiting up to %g s for the glove and a held STOP to resume", self.resume_within_s
        )
        return False

    # -- waiting for the glove after a silence -------------------------------------------------
    def gave_up(self, s: float) -> bool:
        """Waiting, and ``s`` is past the give-up time: the session ends (GLOVE_TIMEOUT)."""
        if self.waiting_since is None or self.resume_within_s is None:
            return False
        if s - self.waiting_since < self.resume_within_s - TIME_EPS_S:
            return False
        self.loop.run_until(self.waiting_since + self.resume_within_s)
        self.error = f"{self.error}; no held STOP from the glove within {self.resume_within_s:g} s"
        log.warning("giving up: %s", self.error)
        self.ended_by = EndReason.GLOVE_TIMEOUT
        return True

    def resync(self, s: float) -> float:
        """A sample after a silence, on a device clock that did not count the silence (a
        CyberGlove's ``t`` counts records): its session time moves to the loop's, never behind."""
        if self.waiting_since is not None and self.t_first is not None and s < self.loop.s:
            self.t_first -= self.loop.s - s
            return self.loop.s
        return s

    def check_resume(self, s: float) -> None:
        """Waiting: STOP held for ``resume_hold_s`` clears the fault and the session goes on."""
        if self.waiting_since is None:
            return
        if self.last_cmd is not Command.STOP:
            self.stop_held_from = None
            return
        if self.stop_held_from is None:
            self.stop_held_from = s
        if s - self.stop_held_from >= self.session.config.resume_hold_s - TIME_EPS_S:
            self.loop.controller.clear_fault()
            log.warning("glove back and STOP held: resuming at %.3f s", s)
            self.glove_losses[-1]["resumed_s"] = s
            self.waiting_since = self.stop_held_from = None
            self.ended_by = EndReason.END

    def lost(self, exc: BaseException, *, wall_s: float | None = None) -> None:
        self.error = str(exc) or type(exc).__name__
        log.warning("glove lost after %d samples: %s; stopping the arm", self.n, self.error)
        self.ended_by = EndReason.GLOVE_LOST
        self.stop(JogStatus.GLOVE_LOST, wall_s=wall_s)

    # -- a live source: the wall clock paces the ticks between samples -----------------------------
    def live(self) -> None:
        old_interval = sys.getswitchinterval()
        sys.setswitchinterval(min(old_interval, LIVE_SWITCH_INTERVAL_S))
        try:
            self._live_loop(GloveFeed(self.session.source))
        finally:
            sys.setswitchinterval(old_interval)

    def _live_loop(self, feed: GloveFeed) -> None:
        loop = self.loop
        while True:
            if self.wall_last is None:
                due = None  # nothing moves before the first sample: wait for it
            else:
                # the next tick is due when the wall clock reaches its start, counted from the
                # last sample's arrival
                due = self.wall_last + (loop.s - self.s_prev)
            item = feed.get(None if due is None else due - time.monotonic())
            if item is None:  # the next tick is due and no sample came
                if self.duration_s is not None and loop.s >= self.duration_s - TIME_EPS_S:
                    if self.waiting_since is None:
                        self.ended_by = EndReason.DURATION
                    return
                if self.waiting_since is not None:  # braked, waiting for the glove
                    if self.gave_up(loop.s + loop.control_period_s):
                        return
                    loop.tick()
                    continue
                if loop.s < self.trip_tick_s() - TIME_EPS_S:
                    loop.tick()
                    continue
                item = feed.get(WATCHDOG_GRACE_S)  # a last chance for a starved reader thread
                if item is None:
                    ends = self.timed_out(None, wall_s=time.monotonic())
                    err = feed.pending_error(0.0)
                    if err is not None:
                        self.error = f"{self.error}; then the glove reported: {err}"
                        if not ends:  # the glove failed while silent: nothing to wait for
                            self.lost(err, wall_s=time.monotonic())
                        return
                    if ends:
                        return
                    continue
            value = item.value
            if value is FeedEnd.END:
                self.finish()
                return
            if isinstance(value, KeyboardInterrupt):
                raise value
            if isinstance(value, BaseException):
                self.lost(value, wall_s=item.wall_s)
                return
            assert isinstance(value, GloveSample)
            s = self.resync(self.session_time(value.t))
            if self.duration_s is not None and s >= self.duration_s - TIME_EPS_S:
                if self.waiting_since is None:
                    self.ended_by = EndReason.DURATION
                loop.run_until(self.duration_s)
                return
            if self.waiting_since is None and self.n and self.trip_tick_s() < s - TIME_EPS_S:
                # the sample clock says a gap, though the wall clock did not notice (a backlog,
                # or a sample taken in the grace that came too late on its own clock)
                if self.timed_out(s, wall_s=item.wall_s):
                    return
            if self.gave_up(s):
                return
            too_fast = self.rate_guard.check(s, item.wall_s)
            if too_fast is not None:
                self.lost(SessionError(f"glove sample {self.n}: {too_fast}"), wall_s=item.wall_s)
                return
            self.wall_last = item.wall_s
            self.take(value, s)
            self.check_resume(s)

    # -- the result --------------------------------------------------------------------------------
    def result(self) -> SessionResult:
        ses, loop = self.session, self.loop
        trace = loop.trace()
        status_ticks: dict[str, int] = {}
        for st in trace.status:
            status_ticks[st.name] = status_ticks.get(st.name, 0) + 1
        p_end, q_end = ses.cell.tcp_pose()
        boxes = {name: (p.tolist(), q.tolist()) for name, (p, q) in ses.cell.box_poses().items()}
        return SessionResult(
            samples=self.n,
            ticks=loop.ticks,
            sim_s=loop.s,
            wall_s=time.perf_counter() - self.wall0,
            command_samples=self.cmd_samples,
            command_runs=self.cmd_runs,
            statuses_seen=list(status_ticks),
            status_ticks=status_ticks,
            spots=self.spots,
            final_tcp_pos_m=p_end.tolist(),
            final_tcp_quat_wxyz=q_end.tolist(),
            boxes=boxes,
            attached=ses.cell.attached(),
            interrupted=self.ended_by is EndReason.INTERRUPTED,
            ended_by=self.ended_by.value,
            error=self.error,
            halt=self.halt,
            glove_losses=self.glove_losses,
            tick_t_s=trace.t_s,
            tcp_pos_m=trace.tcp_pos_m,
            tcp_quat_wxyz=trace.tcp_quat_wxyz,
        )
