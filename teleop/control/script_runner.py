"""Drive the cell from a command script: the loop behind ``glove-teleop jog`` and the golden trajectories.

Each script entry is a command held for its duration: a motion command (jog, STOP, RETURN_TO_POSE, LOOP)
arrives once per glove sample (15 ms), as the spotter would send it while a gesture is held; a one-shot
command (SAVE_POSE, VACUUM_ON, VACUUM_OFF) arrives once, at the start of its entry; NONE sends nothing.
The control loop ticks at 100 Hz (IK), each tick followed by five 2 ms physics steps. Everything runs on
the simulated clock, so the same script gives the same trajectory, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from glove.layout import SAMPLE_PERIOD_S
from teleop.commands.command import Command
from teleop.commands.script import ScriptEntry, script_duration_s
from teleop.control.config import JogConfig
from teleop.control.controller import JogController
from teleop.control.status import JogStatus
from teleop.errors import TeleopError
from teleop.sim.cell import Cell

__all__ = ["CONTROL_PERIOD_S", "JogRun", "arrivals", "run_script"]

CONTROL_PERIOD_S = 0.01
"""IK / control tick (100 Hz, DESIGN §4)."""

_EPS_S = 1e-9


def arrivals(
    entries: Sequence[ScriptEntry], sample_period_s: float = SAMPLE_PERIOD_S
) -> list[tuple[float, int, Command]]:
    """When each command arrives: ``(t_s, entry index, command)``, in time order."""
    out: list[tuple[float, int, Command]] = []
    start = 0.0
    for i, e in enumerate(entries):
        if e.command is Command.NONE:
            pass
        elif e.command.is_one_shot:
            out.append((start, i, e.command))
        else:
            n = max(1, math.ceil(e.duration_s / sample_period_s - _EPS_S))
            out.extend((start + k * sample_period_s, i, e.command) for k in range(n))
        start += e.duration_s
    return out


@dataclass
class JogRun:
    """The per-tick trajectory of a scripted run (arrays, one row per control tick) and its script."""

    entries: list[ScriptEntry]
    mode: str
    t_s: NDArray[np.float64]
    command: list[Command]
    status: list[JogStatus]
    tcp_pos_m: NDArray[np.float64]
    tcp_quat_wxyz: NDArray[np.float64]
    tcp_speed_mps: NDArray[np.float64]
    q_rad: NDArray[np.float64]
    attached: list[str | None]
    box_pos_m: dict[str, NDArray[np.float64]]
    boxes_final: dict[str, tuple[list[float], list[float]]]

    def statuses_seen(self) -> list[str]:
        """Status names in order of first appearance."""
        seen: dict[str, None] = {}
        for s in self.status:
            seen.setdefault(s.name, None)
        return list(seen)

    def summary(self) -> dict:
        counts: dict[str, int] = {}
        for s in self.status:
            counts[s.name] = counts.get(s.name, 0) + 1
        return {
            "mode": self.mode,
            "duration_s": float(self.t_s[-1]) if len(self.t_s) else 0.0,
            "ticks": len(self.t_s),
            "final_tcp_pos": self.tcp_pos_m[-1].tolist(),
            "final_tcp_quat": self.tcp_quat_wxyz[-1].tolist(),
            "boxes": {n: {"pos": p, "quat": q} for n, (p, q) in self.boxes_final.items()},
            "attached": self.attached[-1],
            "max_tcp_speed_mps": float(self.tcp_speed_mps.max()) if len(self.t_s) else 0.0,
            "statuses_seen": self.statuses_seen(),
            "status_ticks": counts,
        }

    def to_json_dict(self) -> dict:
        """The ``jog --json`` document: ``samples`` (one per control tick) and ``summary``."""
        samples = [
            {
                "t": float(self.t_s[i]),
                "command": self.command[i].label,
                "status": self.status[i].name,
                "tcp_pos": self.tcp_pos_m[i].tolist(),
                "tcp_quat": self.tcp_quat_wxyz[i].tolist(),
                "q": self.q_rad[i].tolist(),
                "attached": self.attached[i],
            }
            for i in range(len(self.t_s))
        ]
        return {"samples": samples, "summary": self.summary()}


def run_script(
    entries: Sequence[ScriptEntry],
    *,
    config: JogConfig | None = None,
    cell: Cell | None = None,
    controller: JogController | None = None,
    recorder=None,
    control_period_s: float = CONTROL_PERIOD_S,
    sample_period_s: float = SAMPLE_PERIOD_S,
    on_tick: Callable[[int, int], None] | None = None,
) -> JogRun:
    """Run ``entries`` on ``cell`` (a fresh cell at home when None) and return the trajectory.

    Args:
        entries: the command script (:func:`teleop.commands.script.parse_command_script`).
        config: the controller's configuration (ignored when ``controller`` is given).
        cell, controller: reuse these (the controller must drive this cell).
        recorder: a :class:`teleop.recording.recorder.Recorder`, or None; gets the model, body poses, commands, TCP
            poses and statuses.
        on_tick: called with (tick, total ticks) after each tick, for progress.
    """
    entries = list(entries)
    if not entries:
        raise TeleopError("run_script: the command script is empty")
    cell = cell if cell is not None else Cell()
    ctrl = controller if controller is not None else JogController(cell, config)
    n_phys = round(control_period_s / cell.physics_dt_s)
    if n_phys < 1 or abs(n_phys * cell.physics_dt_s - control_period_s) > 1e-9:
        raise TeleopError(
            f"run_script: the control period {control_period_s} s is not a whole number of physics steps "
            f"({cell.physics_dt_s} s)"
        )
    total_s = script_duration_s(entries)
    n_ticks = max(1, math.ceil(total_s / control_period_s - _EPS_S))
    todo = arrivals(entries, sample_period_s)
    ends = np.cumsum([e.duration_s for e in entries])

    t_arr = np.empty(n_ticks)
    pos = np.empty((n_ticks, 3))
    quat = np.empty((n_ticks, 4))
    speed = np.empty(n_ticks)
    q_arr = np.empty((n_ticks, 6))
    cmds: list[Command] = []
    stats: list[JogStatus] = []
    att: list[str | None] = []
    box_ids = {n: cell.model.body(n).id for n in cell.box_names}
    box_pos = {n: np.empty((n_ticks, 3)) for n in box_ids}
    vel6 = np.empty(6)
    site = cell.tcp_site_id
    if recorder is not None:
        recorder.log_model(cell.model)

    t0 = ctrl.t
    logged: Command | None = None
    logged_entry = -1
    j = 0
    entry = 0
    for k in range(n_ticks):
        t_tick = k * control_period_s
        while j < len(todo) and todo[j][0] <= t_tick + _EPS_S:
            t_cmd, _, c = todo[j]
            ctrl.command(c, t0 + t_cmd)
            if recorder is not None and (c is not logged or todo[j][1] != logged_entry):
                recorder.log_command(t_cmd, c)  # once per entry, not once per glove sample
                logged, logged_entry = c, todo[j][1]
            j += 1
        while entry < len(entries) - 1 and t_tick >= ends[entry] - _EPS_S:
            entry += 1
        q_target = ctrl.step(control_period_s)
        cell.set_arm_target(q_target)
        cell.step(n_phys)
        t = (k + 1) * control_period_s
        p, qw = cell.tcp_pose()
        mujoco.mj_objectVelocity(cell.model, cell.data, mujoco.mjtObj.mjOBJ_SITE, site, vel6, 0)
        t_arr[k] = t
        pos[k] = p
        quat[k] = qw
        speed[k] = float(np.linalg.norm(vel6[3:]))
        q_arr[k] = cell.arm_q()
        cmds.append(entries[entry].command)
        stats.append(ctrl.status)
        att.append(cell.attached())
        for n, b in box_ids.items():
            box_pos[n][k] = cell.data.xpos[b]
        if recorder is not None:
            recorder.log_bodies(t, cell.model, cell.data)
            recorder.log_tcp(t, p, qw)
            recorder.log_status(t, ctrl.status)
        if on_tick is not None:
            on_tick(k + 1, n_ticks)

    boxes = {n: (p.tolist(), q.tolist()) for n, (p, q) in cell.box_poses().items()}
    return JogRun(
        entries=entries,
        mode=ctrl.config.mode.value,
        t_s=t_arr,
        command=cmds,
        status=stats,
        tcp_pos_m=pos,
        tcp_quat_wxyz=quat,
        tcp_speed_mps=speed,
        q_rad=q_arr,
        attached=att,
        box_pos_m=box_pos,
        boxes_final=boxes,
    )
