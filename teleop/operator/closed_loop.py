"""Closed-loop figures of a demo session: what the robot did that the operator did not mean.

The spotting score (:mod:`teleop.operator.truth`) counts insertions and substitutions against the
operator's intended gestures. This module turns them into what a person at the cell feels:

- **false commands**: every insertion and substitution, i.e. a reported gesture change the operator
  did not intend, with the command it gave (Table I, with the button at that sample);
- **false motion commands**: those whose command moves the arm, changes the suction, or saves,
  returns to or loops poses (a false STOP is a false command, not a false motion command);
- **unintended motion**: the TCP path [m] travelled from the start of a false report until the
  next report change plus the braking after it (at most 1 s, or until the next report change);
- rates per hour of session time; the task time against the oracle's
  (:mod:`teleop.operator.oracle`);
- **latencies**: intent → command (the operator's change of intended command to the first tick
  with that command in force, the hand's transition included) and command → motion (a change to a
  motion command to the first tick the TCP moves faster than 1 mm/s), p50 and p95 [ms];
- the **cause** of every false command: the intended holds it lies between (from, to), whether the
  button changed there, and what the operator was doing (``jog``, ``tap``, ``stop``, ``one-shot``,
  ``follow``, ``correction``: the kind of the intent the hand was moving to).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from glove.io.recording import Phase, Recording
from spotting.evaluation.events import Outcome
from teleop.commands import Command, CommandMap
from teleop.operator.truth import SpottingScore, decisions_per_sample

__all__ = ["MOVING_MPS", "ClosedLoopFigures", "FalseCommand", "closed_loop_figures", "percentiles"]

MOVING_MPS = 1e-3
"""The TCP counts as moving above this speed [m/s] (command → motion latency)."""
_BRAKE_TAIL_S = 1.0


@dataclass(frozen=True)
class FalseCommand:
    """One reported gesture change the operator did not intend.

    Attributes:
        t_s: session time of the report [s].
        gesture: the gesture reported.
        command: the command it gave (its label).
        kind: ``insertion`` or ``substitution``.
        previous, next: the intended holds around it (gesture, or None at either end).
        button_change: whether the button differs between those two holds.
        context: what the operator was moving to (the kind of the intent in force at ``t_s``).
        motion: whether the command is a motion one (anything but STOP and NONE).
        motion_m: TCP path travelled under it [m].
    """

    t_s: float
    gesture: str
    command: str
    kind: str
    previous: str | None
    next: str | None
    button_change: bool
    context: str
    motion: bool
    motion_m: float

    @property
    def cause(self) -> str:
        """A short key of the cause: ``"G6->G1 [button] tap"``."""
        a = self.previous or "start"
        b = self.next or "end"
        return f"{a}->{b}{' [button]' if self.button_change else ''} {self.context}"

    def to_dict(self) -> dict:
        return {
            "t_s": round(self.t_s, 4),
            "gesture": self.gesture,
            "command": self.command,
            "kind": self.kind,
            "previous": self.previous,
            "next": self.next,
            "button_change": self.button_change,
            "context": self.context,
            "motion": self.motion,
            "motion_m": self.motion_m,
            "cause": self.cause,
        }


def percentiles(values_s: Sequence[float] | NDArray) -> dict[str, float | None]:
    """``{"p50", "p95", "n"}`` of latencies given in seconds, as milliseconds (None when empty)."""
    v = np.asarray(values_s, dtype=np.float64)
    if v.size == 0:
        return {"p50": None, "p95": None, "n": 0}
    p50, p95 = np.percentile(v, [50, 95]) * 1e3
    return {"p50": float(p50), "p95": float(p95), "n": int(v.size)}


@dataclass(frozen=True)
class ClosedLoopFigures:
    """The closed-loop figures of one session (see the module docstring)."""

    session_s: float
    false: tuple[FalseCommand, ...]
    task_time_s: float | None
    oracle_time_s: float | None
    jog_speed_mps: float
    intent_to_command_s: tuple[float, ...] = field(repr=False)
    command_to_motion_s: tuple[float, ...] = field(repr=False)

    @property
    def false_commands(self) -> int:
        return len(self.false)

    @property
    def false_motion_commands(self) -> int:
        return sum(f.motion for f in self.false)

    def per_hour(self, n: int) -> float:
        """``n`` events per hour of session time."""
        return 3600.0 * n / self.session_s if self.session_s > 0 else 0.0

    @property
    def efficiency(self) -> float | None:
        if not self.task_time_s or self.oracle_time_s is None:
            return None
        return self.oracle_time_s / self.task_time_s

    def to_dict(self) -> dict:
        """The summary keys (``false_commands_per_hour``, ``efficiency``, ``latency_ms``, …)."""
        return {
            "false_commands": self.false_commands,
            "false_commands_per_hour": self.per_hour(self.false_commands),
            "false_motion_commands": self.false_motion_commands,
            "false_motion_commands_per_hour": self.per_hour(self.false_motion_commands),
            "unintended_motion_m": float(sum(f.motion_m for f in self.false)),
            "task_time_s": self.task_time_s,
            "oracle_time_s": self.oracle_time_s,
            "efficiency": self.efficiency,
            "jog_speed_mps": self.jog_speed_mps,
            "latency_ms": {
                "intent_to_command": percentiles(self.intent_to_command_s),
                "command_to_motion": percentiles(self.command_to_motion_s),
            },
            "false_command_list": [f.to_dict() for f in self.false],
        }


def _hold_neighbours(truth: Recording, i: int) -> tuple[int, int]:
    """Indices of the last hold sample at or before ``i`` and the first at or after (-1: none)."""
    hold = np.flatnonzero(np.asarray(truth.phase) == Phase.HOLD)
    k = int(np.searchsorted(hold, i, side="right"))
    before = int(hold[k - 1]) if k > 0 else -1
    k2 = int(np.searchsorted(hold, i, side="left"))
    after = int(hold[k2]) if k2 < hold.size else -1
    return before, after


def _path_m(tick_t: NDArray, pos: NDArray, t0: float, t1: float) -> float:
    sel = np.flatnonzero((tick_t >= t0) & (tick_t <= t1))
    if sel.size == 0:
        return 0.0
    lo = max(int(sel[0]) - 1, 0)
    seg = pos[lo : int(sel[-1]) + 1]
    return float(np.linalg.norm(np.diff(seg, axis=0), axis=1).sum())


def _unintended_path(
    t0: float, spots: Sequence[tuple[float, str | None]], tick_t: NDArray, pos: NDArray
) -> float:
    """Path [m] from a false report at ``t0`` to the next report change, plus the braking after it
    (until the TCP is still, at most 1 s, never past the change after that)."""
    times = [t for t, _ in spots]
    k = int(np.searchsorted(times, t0 + 1e-9, side="right"))  # first change after the report
    end = times[k] if k < len(times) else float(tick_t[-1]) if len(tick_t) else t0
    limit = min(end + _BRAKE_TAIL_S, times[k + 1] if k + 1 < len(times) else np.inf)
    if len(tick_t) > 1:
        dt = np.diff(tick_t)
        speed = np.linalg.norm(np.diff(pos, axis=0), axis=1) / np.where(dt > 0, dt, np.inf)
        still = np.flatnonzero((tick_t[1:] > end) & (tick_t[1:] <= limit) & (speed < MOVING_MPS))
        if still.size:
            limit = float(tick_t[1 + int(still[0])])
    return _path_m(tick_t, pos, t0, limit)


def _latencies(
    intents: Sequence[tuple[float, Command]],
    tick_t: NDArray,
    tick_cmd: Sequence[Command],
    pos: NDArray,
) -> tuple[list[float], list[float]]:
    to_cmd: list[float] = []
    cmds = list(tick_cmd)
    for j, (t_i, cmd) in enumerate(intents):
        if cmd is Command.NONE:
            continue
        t_next = intents[j + 1][0] if j + 1 < len(intents) else np.inf
        k0 = int(np.searchsorted(tick_t, t_i, side="left"))
        for k in range(k0, len(cmds)):
            if tick_t[k] >= t_next:
                break
            if cmds[k] is cmd:
                to_cmd.append(float(tick_t[k] - t_i))
                break
    to_motion: list[float] = []
    if len(tick_t) > 1:
        dt = np.diff(tick_t)
        speed = np.concatenate(
            [[0.0], np.linalg.norm(np.diff(pos, axis=0), axis=1) / np.where(dt > 0, dt, np.inf)]
        )
        prev = Command.NONE
        for k, c in enumerate(cmds):
            moving_cmd = c.is_jog or c in (Command.RETURN_TO_POSE, Command.LOOP)
            if c is not prev and moving_cmd:
                t_c = tick_t[k - 1] if k > 0 else 0.0
                for j in range(k, len(cmds)):
                    if cmds[j] is not c:
                        break
                    if speed[j] > MOVING_MPS:
                        to_motion.append(float(tick_t[j] - t_c))
                        break
            prev = c
    return to_cmd, to_motion


def closed_loop_figures(
    truth: Recording,
    score: SpottingScore,
    spots: Sequence[tuple[float, str | None]],
    command_map: CommandMap,
    *,
    intents: Sequence[tuple[float, Command]],
    intent_kinds: Sequence[str],
    tick_t_s: NDArray,
    tick_command: Sequence[Command],
    tcp_pos_m: NDArray,
    session_s: float,
    task_time_s: float | None,
    oracle_time_s: float | None,
    jog_speed_mps: float,
) -> ClosedLoopFigures:
    """The figures of one session.

    Args:
        truth: the operator's glove stream with its ground truth (sample times from 0, the
            session's clock).
        score: :func:`~teleop.operator.truth.score_spotting` of that stream.
        spots: the session's reported gesture changes ``(session time, gesture)``.
        command_map: the (gesture, button) → command table of the session.
        intents, intent_kinds: the operator's intended commands ``(time, command)`` and why each
            was made (:attr:`~teleop.operator.operator.SimulatedOperator.intent_kinds`).
        tick_t_s, tick_command, tcp_pos_m: per control tick, its end time, the command in force
            and the TCP position.
        session_s: the session's length [s] (rates are per hour of it).
        task_time_s, oracle_time_s: the task's end and its oracle's [s] (None: unknown).
        jog_speed_mps: the controller's jog speed.
    """
    t = np.asarray(truth.t, dtype=np.float64)
    t = t - t[0] if t.size else t
    button = np.asarray(truth.button, dtype=bool)
    tick_t = np.asarray(tick_t_s, dtype=np.float64)
    pos = np.asarray(tcp_pos_m, dtype=np.float64)
    intent_t = np.array([it for it, _ in intents], dtype=np.float64)
    # (sample index, gesture reported, kind, first sample of the hold it lies in or -1)
    events: list[tuple[int, str, str, int]] = [
        (ins.index, ins.gesture, "insertion", -1) for ins in score.metrics.insertions
    ]
    # a substitution is a false command where a wrong gesture's report starts inside the hold (a
    # report left over from before the hold that lingers into it is a late release, not a change)
    dec = decisions_per_sample(t, spots)
    for h in score.metrics.holds:
        if h.outcome is not Outcome.SUBSTITUTION:
            continue
        for i in range(max(h.start, 1), h.stop):
            if dec[i] != dec[i - 1] and dec[i] not in (None, h.gesture):
                events.append((i, str(dec[i]), "substitution", h.start))
                break
    false: list[FalseCommand] = []
    names = truth.class_names
    known = set(command_map.gestures)
    for i, gesture, kind, hold_start in sorted(events):
        if kind == "substitution":  # between the hold before this one and this hold
            before = _hold_neighbours(truth, hold_start - 1)[0] if hold_start > 0 else -1
            after = hold_start
        else:
            before, after = _hold_neighbours(truth, i)
        prev = names[int(truth.label[before])] if before >= 0 else None
        nxt = names[int(truth.label[after])] if after >= 0 else None
        b_change = bool(before >= 0 and after >= 0 and button[before] != button[after])
        cmd = command_map.lookup(gesture, bool(button[i])) if gesture in known else None
        k = int(np.searchsorted(intent_t, t[i], side="right")) - 1
        context = intent_kinds[k] if 0 <= k < len(intent_kinds) else "start"
        motion = cmd is not None and cmd not in (Command.NONE, Command.STOP)
        false.append(
            FalseCommand(
                t_s=float(t[i]),
                gesture=gesture,
                command=cmd.label if cmd is not None else "?",
                kind=kind,
                previous=prev,
                next=nxt,
                button_change=b_change,
                context=context,
                motion=motion,
                motion_m=_unintended_path(float(t[i]), spots, tick_t, pos) if motion else 0.0,
            )
        )
    to_cmd, to_motion = _latencies(intents, tick_t, tick_command, pos)
    return ClosedLoopFigures(
        session_s=float(session_s),
        false=tuple(false),
        task_time_s=task_time_s,
        oracle_time_s=oracle_time_s,
        jog_speed_mps=float(jog_speed_mps),
        intent_to_command_s=tuple(to_cmd),
        command_to_motion_s=tuple(to_motion),
    )
