"""teleop.control.script_runner: when script commands arrive, and the run's record."""

from __future__ import annotations

import pytest

from teleop.commands.command import Command
from teleop.commands.script import parse_command_script
from teleop.control.script_runner import arrivals, run_script
from teleop.errors import TeleopError


def test_motion_commands_arrive_every_glove_sample_one_shots_once_none_never():
    got = arrivals(
        parse_command_script("X+ 0.045; VACUUM_ON 0; NONE 0.5; STOP 0.03; SAVE_POSE 0.2")
    )
    assert [(round(t, 6), c) for t, _, c in got] == [
        (0.0, Command.X_PLUS),
        (0.015, Command.X_PLUS),
        (0.03, Command.X_PLUS),
        (0.045, Command.VACUUM_ON),
        (0.545, Command.STOP),
        (0.56, Command.STOP),
        (0.575, Command.SAVE_POSE),
    ]


def test_a_run_records_one_row_per_control_tick():
    r = run_script(parse_command_script("Y+ 0.25; NONE 0.05"))
    assert len(r.t_s) == 30 and r.t_s[0] == pytest.approx(0.01) and r.t_s[-1] == pytest.approx(0.30)
    assert r.command[0] is Command.Y_PLUS and r.command[-1] is Command.NONE
    assert (
        r.tcp_pos_m.shape == (30, 3)
        and r.q_rad.shape == (30, 6)
        and r.tcp_quat_wxyz.shape == (30, 4)
    )
    assert set(r.box_pos_m) == {"box_small", "box_medium", "box_large"}
    summary = r.summary()
    assert summary["ticks"] == 30 and summary["statuses_seen"] == ["OK"]


def test_a_control_period_that_is_not_whole_physics_steps_is_refused():
    with pytest.raises(TeleopError, match="not a whole number of physics steps"):
        run_script(parse_command_script("STOP 0.1"), control_period_s=0.005)  # 2.5 physics steps


def test_an_empty_script_is_refused():
    with pytest.raises(TeleopError, match="empty"):
        run_script([])
