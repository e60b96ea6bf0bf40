"""The oracle time of a task: the real controller and cell driven by an exact command script."""

from __future__ import annotations

import numpy as np
import pytest

import teleop.operator.oracle as oracle_mod
from teleop.commands import Command
from teleop.control import JogConfig, JogMode
from teleop.errors import TeleopError
from teleop.operator.oracle import OracleResult, oracle_time
from teleop.operator.tasks import Goal, GoalKind, Scene, Task, task_by_name
from teleop.sim.cell import Cell


def _hold(speed_mps: float) -> JogConfig:
    return JogConfig(mode=JogMode.HOLD, linear_speed_mps=speed_mps)


def _ideal_moves_m(task: Task, cell: Cell) -> list[float]:
    """The distance [m] of every motion of ``task`` on a perfect arm (each axis exactly to its
    target, the box gripped where it stands, RETURN and LOOP in straight lines)."""
    scene = Scene.from_cell(cell)
    start = cell.tcp_pose()[0]
    p = start.copy()
    grip = np.zeros(3)  # box centre - TCP while held
    saved: list[np.ndarray] = []
    moves: list[float] = []
    for g in task.goals:
        if g.kind is GoalKind.MOVE:
            target = scene.point(g.ref, start, p) + np.array(g.offset_m)
            for i in ("xyz".index(a) for a in g.axes):
                e = target[i] - p[i] - (grip[i] if g.subject == "box" else 0.0)
                if abs(e) > g.tol_m:
                    moves.append(abs(e))
                    p[i] += e
        elif g.command is Command.VACUUM_ON:
            assert task.place_box is not None
            grip = scene.boxes[task.place_box] - p
        elif g.command is Command.VACUUM_OFF:
            grip = np.zeros(3)
        elif g.command is Command.SAVE_POSE:
            saved.append(p.copy())
        else:
            for q in [saved[-1]] if g.kind is GoalKind.RETURN else saved:
                moves.append(float(np.linalg.norm(q - p)))
                p = q.copy()
    return moves


@pytest.fixture(scope="module")
def pick_place_010() -> tuple[OracleResult, Cell]:
    cell = Cell()
    return oracle_time(task_by_name("pick-place"), jog_config=_hold(0.10), cell=cell), cell


def test_pick_place_puts_the_box_on_the_tray_within_the_geometric_bounds(pick_place_010):
    result, cell = pick_place_010
    assert result.success
    assert cell.attached() is None
    box = cell.box_positions()["box_medium"]
    assert np.linalg.norm(box[:2] - cell.tray_position()[:2]) < 0.02
    assert [name for name, _t in result.goals] == [g.name for g in task_by_name("pick-place").goals]
    times = [t for _name, t in result.goals]
    assert times == sorted(times) and result.time_s == times[-1] > 0.0
    # the bounds come from geometry: never faster than the jog speed, and within 3x of full speed
    # plus an acceleration and a braking (v/a) per motion
    cfg = _hold(0.10)
    moves = _ideal_moves_m(task_by_name("pick-place"), Cell())
    lower = sum(moves) / cfg.linear_speed_mps
    upper = 3.0 * sum(
        d / cfg.linear_speed_mps + cfg.linear_speed_mps / cfg.linear_accel_mps2 for d in moves
    )
    assert lower < result.time_s < upper
    # the script: each jog is ended by STOP, the grip and the release are one-shots
    labels = [label for _t, label in result.commands]
    assert labels.count("VACUUM_ON") == labels.count("VACUUM_OFF") == 1
    assert labels[-1] == "STOP"


def test_a_faster_jog_gives_a_shorter_oracle_time(pick_place_010):
    slow = oracle_time(task_by_name("pick-place"), jog_config=_hold(0.05))
    assert slow.success
    assert pick_place_010[0].time_s < slow.time_s


def test_task_all_does_the_return_and_the_loop():
    result = oracle_time(task_by_name("all"), jog_config=_hold(0.10))
    assert result.success
    names = [name for name, _t in result.goals]
    assert names[-2:] == ["return", "loop"]
    labels = [label for _t, label in result.commands]
    assert labels.count("SAVE_POSE") == 2
    assert "RETURN_TO_POSE" in labels and "LOOP" in labels


def test_the_oracle_is_deterministic(pick_place_010):
    again = oracle_time(task_by_name("pick-place"), jog_config=_hold(0.10))
    assert again == pick_place_010[0]


def test_latched_mode_and_a_lead_in():
    cfg = JogConfig(mode=JogMode.LATCHED, linear_speed_mps=0.10)
    task = Task("down", (Goal("down", GoalKind.MOVE, "here", (0.0, 0.0, -0.05), "z", 0.002),))
    cell = Cell()
    z0 = cell.tcp_pose()[0][2]
    result = oracle_time(task, jog_config=cfg, lead_in_s=0.5, cell=cell)
    assert result.success
    assert result.commands[0] == (0.5, "Z-") and result.commands[-1][1] == "STOP"
    assert abs(cell.tcp_pose()[0][2] - (z0 - 0.05)) <= 0.002
    # 5 cm at 0.1 m/s with a 0.5 s ramp up and down: 1 s of motion, then the servos settle
    assert 0.5 + 0.9 < result.time_s < 0.5 + 1.3


def test_a_return_before_any_saved_pose_is_an_error():
    task = Task("bad", (Goal("return", GoalKind.RETURN),))
    with pytest.raises(TeleopError, match="saved pose"):
        oracle_time(task, jog_config=_hold(0.10))


def test_a_grip_with_nothing_under_the_cup_is_an_error():
    task = Task("bad", (Goal("grip", GoalKind.COMMAND, command=Command.VACUUM_ON),))
    with pytest.raises(TeleopError, match="VACUUM_ON"):
        oracle_time(task, jog_config=_hold(0.10))


def test_an_unreachable_goal_is_an_error(monkeypatch):
    monkeypatch.setattr(oracle_mod, "GOAL_TIMEOUT_S", 2.0)
    task = Task("far", (Goal("far", GoalKind.MOVE, "start", (0.5, 0.0, 0.0), "x"),))
    with pytest.raises(TeleopError, match="not reached within 2 s"):
        oracle_time(task, jog_config=_hold(0.10))
