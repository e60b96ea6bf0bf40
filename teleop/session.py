"""The end-to-end session: glove source → spotter → command map → control loop → recorder.

The glove's sample clock drives everything (DESIGN §4). Session time ``s`` is the sample's ``t``
minus the first sample's ``t``. The :class:`~teleop.control.loop.ControlLoop` ticks every
``control_period_s`` (100 Hz); tick ``k`` starts at ``s = k * control_period_s``. When a sample
arrives at ``s``, every tick that starts before ``s`` runs first, then the sample is spotted and its
command handed to the loop, so the tick starting at ``s`` sees it (the interleaving of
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
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from glove.layout import SAMPLE_PERIOD_S
from glove.source import GloveSource
from teleop.commands.command import Command
from teleop.commands.command_map import CommandMap
from teleop.control.loop import CONTROL_PERIOD_S, TIME_EPS_S, ControlLoop, TickListener
from teleop.errors import TeleopError
from teleop.protocols import Controller, GestureSpotter, RobotCell, SessionRecorder

__all__ = ["Session", "SessionConfig", "SessionError", "SessionResult"]

log = logging.getLogger(__name__)


class SessionError(TeleopError):
    """A session cannot run: bad settings, a glove stream whose clock goes backwards."""


@dataclass(frozen=True)
class SessionConfig:
    """How a session runs its clock.

    Attributes:
        control_period_s: the control (IK) tick; a whole number of the cell's physics steps.
        tail_s: simulated time run after the last sample when the source ends (at least the sample
            period, so the last sample's command is acted on).
    """

    control_period_s: float = CONTROL_PERIOD_S
    tail_s: float = SAMPLE_PERIOD_S

    def __post_init__(self) -> None:
        for name in ("control_period_s", "tail_s"):
            v = getattr(self, name)
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or not math.isfinite(v)
                or v <= 0
            ):
                raise SessionError(
                    f"SessionConfig.{name}: expected a finite number of seconds > 0, got {v!r}"
                )
            object.__setattr__(self, name, float(v))


@dataclass
class SessionResult:
    """What a session did.

    Attributes:
        samples: glove samples processed.
        ticks: control ticks run.
        sim_s: simulated seconds (ticks × control period).
        wall_s: wall-clock seconds of :meth:`Session.run`.
        command_samples: command label → samples on which it was sent (``NONE`` included).
        command_runs: command label → how many times it started (a change from another command).
        statuses_seen: controller status names in order of first appearance.
        status_ticks: status name → ticks.
        spots: the reported gesture's changes, ``(session time [s], gesture or None)``.
        final_tcp_pos_m, final_tcp_quat_wxyz: the TCP pose at the end.
        boxes: box name → ``(position [m], quaternion wxyz)`` at the end.
        attached: the box held by the vacuum at the end, or None.
        interrupted: the run was stopped by KeyboardInterrupt (a serial glove has no end).
        tick_t_s: (ticks,) session time at the end of each tick.
        tcp_pos_m: (ticks, 3) TCP position after each tick.
        tcp_quat_wxyz: (ticks, 4) TCP orientation after each tick.
    """

    samples: int
    ticks: int
    sim_s: float
    wall_s: float
    command_samples: dict[str, int]
    command_runs: dict[str, int]
    statuses_seen: list[str]
    status_ticks: dict[str, int]
    spots: list[tuple[float, str | None]]
    final_tcp_pos_m: list[float]
    final_tcp_quat_wxyz: list[float]
    boxes: dict[str, tuple[list[float], list[float]]]
    attached: str | None
    interrupted: bool = False
    tick_t_s: NDArray[np.float64] = field(default_factory=lambda: np.empty(0), repr=False)
    tcp_pos_m: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 3)), repr=False)
    tcp_quat_wxyz: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 4)), repr=False)

    def to_json_dict(self) -> dict:
        """The ``run --json`` document (the per-tick arrays are left out)."""
        return {
            "samples": self.samples,
            "ticks": self.ticks,
            "sim_s": self.sim_s,
            "wall_s": self.wall_s,
            "command_samples": dict(self.command_samples),
            "command_runs": dict(self.command_runs),
            "statuses_seen": list(self.statuses_seen),
            "status_ticks": dict(self.status_ticks),
            "spots": [{"t": t, "gesture": g} for t, g in self.spots],
            "final_tcp_pos": list(self.final_tcp_pos_m),
            "final_tcp_quat": list(self.final_tcp_quat_wxyz),
            "boxes": {n: {"pos": p, "quat": q} for n, (p, q) in self.boxes.items()},
            "attached": self.attached,
            "interrupted": self.interrupted,
        }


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

    def run(
        self,
        duration_s: float | None = None,
        progress: Callable[[int, int | None], None] | None = None,
    ) -> SessionResult:
        """Run until the source ends, ``duration_s`` of session time, or KeyboardInterrupt.

        A session runs once (its loop's clock and trace carry on otherwise).

        Args:
            duration_s: stop at this session time [s] (samples at or after it are not read).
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
        wall0 = time.perf_counter()
        loop, rec, spotter = self.loop, self.recorder, self.spotter
        try:
            total: int | None = len(self.source)  # type: ignore[arg-type]
        except TypeError:
            total = None
        spotter.reset()
        net1_names = list(spotter.gesture_classes)
        net2_names = list(spotter.nongesture_classes) or None

        cmd_samples: dict[str, int] = {}
        cmd_runs: dict[str, int] = {}
        spots: list[tuple[float, str | None]] = []
        t_first: float | None = None
        s_prev = -math.inf
        n = 0
        last_cmd: Command | None = None
        last_gesture: str | None = None
        interrupted = False
        end_s: float | None = None
        try:
            for sample in self.source:
                if t_first is None:
                    t_first = float(sample.t)
                s = float(sample.t) - t_first
                if s < s_prev:
                    raise SessionError(
                        f"glove sample {n}: time {sample.t!r} s is before the previous sample's "
                        f"{s_prev + t_first!r} s; expected a non-decreasing sample clock"
                    )
                if duration_s is not None and s >= duration_s - TIME_EPS_S:
                    end_s = duration_s
                    break
                s_prev = s
                loop.run_until(s)
                spot = spotter.push(sample)
                cmd = self.command_map.lookup(spot.gesture, sample.button)
                if rec is not None:
                    rec.log_glove(s, n, sample.angles, sample.button)
                    rec.log_spot(s, spot, net1_names=net1_names, net2_names=net2_names)
                loop.command(cmd, s)
                label = cmd.label
                cmd_samples[label] = cmd_samples.get(label, 0) + 1
                if cmd is not last_cmd:
                    cmd_runs[label] = cmd_runs.get(label, 0) + 1
                if spot.gesture != last_gesture or n == 0:
                    spots.append((s, spot.gesture))
                    last_gesture = spot.gesture
                last_cmd = cmd
                n += 1
                if progress is not None:
                    progress(n, total)
            if end_s is None:
                end_s = s_prev + self.config.tail_s if n else 0.0
                if duration_s is not None:
                    end_s = min(end_s, duration_s)
            loop.run_until(end_s)
        except KeyboardInterrupt:
            interrupted = True
            log.info("session interrupted after %d samples", n)
        trace = loop.trace()
        status_ticks: dict[str, int] = {}
        for st in trace.status:
            status_ticks[st.name] = status_ticks.get(st.name, 0) + 1
        p_end, q_end = self.cell.tcp_pose()
        boxes = {name: (p.tolist(), q.tolist()) for name, (p, q) in self.cell.box_poses().items()}
        return SessionResult(
            samples=n,
            ticks=loop.ticks,
            sim_s=loop.s,
            wall_s=time.perf_counter() - wall0,
            command_samples=cmd_samples,
            command_runs=cmd_runs,
            statuses_seen=list(status_ticks),
            status_ticks=status_ticks,
            spots=spots,
            final_tcp_pos_m=p_end.tolist(),
            final_tcp_quat_wxyz=q_end.tolist(),
            boxes=boxes,
            attached=self.cell.attached(),
            interrupted=interrupted,
            tick_t_s=trace.t_s,
            tcp_pos_m=trace.tcp_pos_m,
            tcp_quat_wxyz=trace.tcp_quat_wxyz,
        )
