"""teleop.control.controller.JogController: jog accuracy, modes, saved poses, safety, repeats."""

from __future__ import annotations

import logging
import math

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from teleop.commands.command import Command
from teleop.commands.script import ScriptEntry, parse_command_script
from teleop.control.config import MAX_JOG_SPEED_MPS, JogConfig, JogMode
from teleop.control.controller import JogController
from teleop.control.script_runner import run_script
from teleop.control.status import JogStatus
from teleop.errors import TeleopError
from teleop.frames import matrix_to_rotvec
from teleop.sim.arm_model import ArmModel
from teleop.sim.cell import Cell

AXES = {"X": 0, "Y": 1, "Z": 2}


def run(script: str, **config):
    return run_script(parse_command_script(script), config=JogConfig(**config))


def _matrix(q) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=np.float64))
    return m.reshape(3, 3)


def _rotvec_between(q0, q1) -> np.ndarray:
    """World-frame rotation vector taking orientation q0 (wxyz) to q1."""
    return matrix_to_rotvec(_matrix(q1) @ _matrix(q0).T)


def _angle_between(q0, q1) -> float:
    """The rotation angle [rad] between two orientations (wxyz)."""
    return float(np.linalg.norm(_rotvec_between(q0, q1)))


@pytest.fixture(scope="module")
def arm() -> ArmModel:
    return ArmModel()


@pytest.mark.parametrize("label", ["X+", "X-", "Y+", "Y-", "Z+", "Z-"])
def test_translation_moves_speed_times_time_along_the_axis_only(label):
    hold_s, speed = 0.8, 0.10
    r = run(f"{label} {hold_s}; STOP 0.8", linear_speed_mps=speed)
    d = r.tcp_pos_m[-1] - r.tcp_pos_m[0]
    axis = AXES[label[0]]
    sign = 1 if label[1] == "+" else -1
    expected = speed * hold_s
    assert sign * d[axis] == pytest.approx(expected, rel=0.02)
    across = np.delete(d, axis)
    assert np.all(np.abs(across) < 1e-3)
    assert math.degrees(_angle_between(r.tcp_quat_wxyz[0], r.tcp_quat_wxyz[-1])) < 0.5
    assert set(r.statuses_seen()) == {"OK"}


@pytest.mark.parametrize("label", ["RX+", "RX-", "RY+", "RY-", "RZ+", "RZ-"])
def test_rotation_turns_about_the_world_axis_through_the_tcp(label):
    hold_s, rate = 0.5, 0.5
    r = run(f"{label} {hold_s}; STOP 0.7", angular_speed_rps=rate)
    rv = _rotvec_between(r.tcp_quat_wxyz[0], r.tcp_quat_wxyz[-1])
    axis = AXES[label[1]]
    sign = 1 if label[2] == "+" else -1
    assert sign * rv[axis] == pytest.approx(rate * hold_s, rel=0.02)
    assert np.all(np.abs(np.delete(rv, axis)) < math.radians(0.5))
    assert np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1).max() < 1e-3  # the TCP stays put


@pytest.mark.parametrize("speed", [0.10, MAX_JOG_SPEED_MPS])
@pytest.mark.parametrize("label", ["X+", "Z-", "Y-"])
def test_a_command_lasting_one_glove_sample_moves_less_than_a_millimetre(label, speed):
    r = run(f"{label} 0.015; NONE 1.0", linear_speed_mps=speed)
    assert np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1).max() < 1e-3
    assert "TIMEOUT" in r.statuses_seen()


def test_hold_to_jog_halts_when_commands_stop_arriving_but_latched_keeps_going():
    hold = run("X- 0.6; NONE 1.5", mode="hold")
    latched = run("X- 0.6; NONE 1.5", mode="latched")
    assert "TIMEOUT" in hold.statuses_seen() and "TIMEOUT" not in latched.statuses_seen()
    assert hold.tcp_speed_mps[-20:].max() < 1e-3  # halted
    assert latched.tcp_speed_mps[-20:].min() > 0.09  # still jogging at 0.1 m/s
    d_hold = hold.tcp_pos_m[0, 0] - hold.tcp_pos_m[-1, 0]
    # hold: ramp to 0.1 m/s in 0.5 s, 0.1 s more, then brake: about 0.1 * 0.7 m
    assert d_hold == pytest.approx(0.07, abs=0.005)
    assert (
        latched.tcp_pos_m[0, 0] - latched.tcp_pos_m[-1, 0] > 0.17
    )  # 0.1 m/s for 2.1 s less the ramp


def test_stop_halts_smoothly_in_latched_mode():
    r = run("Y+ 0.1; NONE 0.9; STOP 1.0", mode="latched")
    stop_at = int(round(1.0 / 0.01))
    speeds = r.tcp_speed_mps[stop_at:]
    assert speeds[-1] < 1e-3
    dv = np.diff(r.tcp_speed_mps) / 0.01
    assert np.abs(dv).max() < 0.4  # accelerations within twice the 0.2 m/s² limit (servo ripple)


def test_return_to_pose_goes_back_in_a_straight_line_at_jog_speed():
    r = run(
        "X- 0.8; STOP 0.6; SAVE_POSE 0; Y+ 0.8; Z+ 0.6; RZ+ 0.4; STOP 0.6; "
        "RETURN_TO_POSE 3.0; STOP 0.3"
    )
    ends = np.cumsum([e.duration_s for e in r.entries])
    i_saved = int(round(ends[2] / 0.01))
    i_ret0 = int(round(ends[6] / 0.01))
    i_ret1 = int(round(ends[7] / 0.01))
    saved_p, saved_q = r.tcp_pos_m[i_saved], r.tcp_quat_wxyz[i_saved]
    start_p = r.tcp_pos_m[i_ret0]
    u = (saved_p - start_p) / np.linalg.norm(saved_p - start_p)
    seg = r.tcp_pos_m[i_ret0:i_ret1] - start_p
    off_line = np.linalg.norm(seg - np.outer(seg @ u, u), axis=1)
    assert off_line.max() < 1e-3
    assert r.tcp_speed_mps[i_ret0:].max() < 0.10 * 1.02
    assert np.linalg.norm(r.tcp_pos_m[-1] - saved_p) < 1e-3
    assert math.degrees(_angle_between(r.tcp_quat_wxyz[-1], saved_q)) < 0.5  # RZ+ undone


def test_return_reaches_the_saved_pose_exactly():
    cell = Cell()
    ctrl = JogController(cell)
    run_script(
        parse_command_script("X- 0.6; STOP 0.6; SAVE_POSE 0; Y- 0.7; RX+ 0.5; STOP 0.7"),
        cell=cell,
        controller=ctrl,
    )
    saved_p, saved_r = ctrl.saved_poses[-1]
    run_script(parse_command_script("RETURN_TO_POSE 3.0; STOP 0.3"), cell=cell, controller=ctrl)
    p, quat = cell.tcp_pose()
    assert np.linalg.norm(p - saved_p) < 5e-4
    assert math.degrees(np.linalg.norm(matrix_to_rotvec(saved_r @ _matrix(quat).T))) < 0.1


def test_loop_cycles_through_the_saved_poses_until_stop():
    cell = Cell()
    ctrl = JogController(cell)
    script = "SAVE_POSE 0; Y+ 0.6; STOP 0.6; SAVE_POSE 0; LOOP 6.0; STOP 0.8"
    r = run_script(parse_command_script(script), cell=cell, controller=ctrl)
    y0, y1 = ctrl.saved_poses[0][0][1], ctrl.saved_poses[1][0][1]
    ends = np.cumsum([e.duration_s for e in r.entries])
    seg = r.tcp_pos_m[int(round(ends[3] / 0.01)) : int(round(ends[4] / 0.01)), 1]
    near0 = np.abs(seg - y0) < 1e-3
    near1 = np.abs(seg - y1) < 1e-3
    # visits: count entries into each neighbourhood
    visits0 = int(np.sum(near0[1:] & ~near0[:-1]))
    visits1 = int(np.sum(near1[1:] & ~near1[:-1]))
    assert visits0 >= 2 and visits1 >= 1
    assert r.tcp_speed_mps[-5:].max() < 1e-3  # STOP ended the loop


def test_a_jog_command_ends_a_latched_loop():
    cell = Cell()
    ctrl = JogController(cell, JogConfig(mode=JogMode.LATCHED))
    run_script(
        parse_command_script("SAVE_POSE 0; Y+ 0.6; STOP 0.6; SAVE_POSE 0; LOOP 0.1; NONE 1.0"),
        cell=cell,
        controller=ctrl,
    )
    assert ctrl.motion.name == "LOOP"
    run_script(parse_command_script("Z+ 0.1"), cell=cell, controller=ctrl)
    assert ctrl.motion.name == "JOG" and ctrl.jog_command is Command.Z_PLUS


def test_one_shot_commands_fire_once_while_they_keep_arriving():
    cell = Cell()
    ctrl = JogController(cell)
    for i in range(20):
        ctrl.command(Command.SAVE_POSE, i * 0.015)
    assert len(ctrl.saved_poses) == 1
    ctrl.command(Command.SAVE_POSE, 1.0)  # a new gesture later: a second pose
    assert len(ctrl.saved_poses) == 2


def test_return_without_a_saved_pose_does_nothing_and_warns(caplog):
    with caplog.at_level(logging.WARNING, logger="teleop.control.controller"):
        r = run("RETURN_TO_POSE 0.5")
    assert "no saved pose" in caplog.text
    assert np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1).max() < 1e-4


def test_nothing_to_grip_is_reported_on_the_next_tick():
    r = run("VACUUM_ON 0; STOP 0.05")
    assert r.status[0] is JogStatus.NOTHING_TO_GRIP
    assert all(s is JogStatus.OK for s in r.status[1:])


def test_the_stretched_elbow_slows_the_jog_smoothly(arm):
    r = run("X+ 3.0; STOP 0.5")
    assert "DECELERATE_SINGULARITY" in r.statuses_seen()
    conds = [arm.condition_number(q) for q in r.q_rad]
    assert max(conds) < JogConfig().singularity_halt_cond
    qd = np.abs(np.diff(r.q_rad, axis=0)).max(axis=0) / 0.01
    assert np.all(qd <= arm.max_speed_rps * JogConfig().joint_speed_fraction * 1.05)
    accel = np.abs(np.diff(r.tcp_speed_mps)) / 0.01
    assert accel.max() < 0.4  # no sudden stop: within twice the 0.2 m/s² ramp (servo ripple)


def test_the_wrist_singularity_decelerates_then_halts_without_a_jump(arm):
    r = run("RY- 4.0; STOP 0.5")
    seen = r.statuses_seen()
    assert seen.index("DECELERATE_SINGULARITY") < seen.index("HALT_SINGULARITY")
    cfg = JogConfig()
    conds = [arm.condition_number(q) for q in r.q_rad]
    assert max(conds) < cfg.singularity_halt_cond
    assert np.degrees(np.abs(r.q_rad[:, 4]).min()) > 3.0  # J5 never reaches 0
    qd = np.abs(np.diff(r.q_rad, axis=0)).max(axis=0) / 0.01
    assert np.all(qd <= arm.max_speed_rps * cfg.joint_speed_fraction * 1.05)
    assert np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1).max() < 1e-3


def test_joint_limit_halts_before_the_limit_and_the_tcp_stays_put(arm):
    r = run("RY+ 2.0; STOP 0.5")
    assert "JOINT_BOUND" in r.statuses_seen()
    cfg = JogConfig()
    j5 = r.q_rad[:, 4]
    assert j5.max() <= arm.q_upper[4] - cfg.joint_margin_rad + 1e-3
    assert np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1).max() < 1e-3


def test_fence_stops_the_tcp_on_the_fence():
    r = run("X- 4.0; STOP 0.5")
    assert "FENCE" in r.statuses_seen()
    lo = JogConfig().fence_lower_m[0]
    assert r.tcp_pos_m[:, 0].min() >= lo - 5e-4
    assert r.tcp_pos_m[-1, 0] == pytest.approx(lo, abs=2e-3)


def test_collision_slowdown_keeps_the_arm_off_the_table(arm):
    # a free spot of the table: between box_medium (y >= -0.03) and box_large (y <= -0.14)
    r = run("Y- 0.8; STOP 0.6; Z- 4.0; STOP 0.5")
    assert "COLLISION" in r.statuses_seen()
    d = [arm.min_obstacle_distance(q, 0.1) for q in r.q_rad]
    assert min(d) > 0.01


def test_the_same_script_gives_the_same_trajectory_bit_for_bit():
    script = "X+ 0.3; RZ- 0.3; SAVE_POSE 0; Z- 0.4; RETURN_TO_POSE 1.0; STOP 0.3"
    a, b = run(script), run(script)
    np.testing.assert_array_equal(a.tcp_pos_m, b.tcp_pos_m)
    np.testing.assert_array_equal(a.q_rad, b.q_rad)
    assert a.status == b.status


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"linear_speed_mps": 0.3}, r"0 < speed <= 0.25 m/s \(ISO 10218-1"),
        ({"linear_speed_mps": 0.0}, "linear_speed_mps"),
        ({"mode": "sticky"}, "expected 'hold' or 'latched'"),
        ({"fence_lower_m": (0.9, 0, 0)}, "fence_lower_m < fence_upper_m"),
        (
            {"singularity_decelerate_cond": 90.0},
            "singularity_decelerate_cond < singularity_halt_cond",
        ),
        ({"hold_timeout_s": 0.0}, "hold_timeout_s"),
        ({"angular_accel_rps2": math.nan}, "angular_accel_rps2"),
    ],
)
def test_config_rejects_bad_values_naming_the_field(kwargs, match):
    with pytest.raises(TeleopError, match=match):
        JogConfig(**kwargs)


def test_config_accepts_the_mode_by_name():
    assert JogConfig(mode="latched").mode is JogMode.LATCHED


def test_step_and_command_validate_their_input():
    ctrl = JogController(Cell())
    with pytest.raises(TeleopError, match="0 < dt_s"):
        ctrl.step(0.0)
    with pytest.raises(TeleopError, match="expected a Command"):
        ctrl.command("X+", 0.0)


_MOTION = [c for c in Command if c.is_jog] + [Command.STOP, Command.NONE]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    steps=st.lists(
        st.tuples(st.sampled_from(_MOTION), st.floats(min_value=0.05, max_value=1.2)),
        min_size=2,
        max_size=6,
    ),
    mode=st.sampled_from(["hold", "latched"]),
    speed=st.sampled_from([0.10, MAX_JOG_SPEED_MPS]),
)
def test_random_scripts_never_pass_a_joint_limit_the_fence_or_the_speed_limit(steps, mode, speed):
    entries = [ScriptEntry(c, d) for c, d in steps]
    r = run_script(entries, config=JogConfig(mode=mode, linear_speed_mps=speed))
    arm = ArmModel()
    assert np.all(r.q_rad >= arm.q_lower) and np.all(r.q_rad <= arm.q_upper)
    cfg = JogConfig()
    assert np.all(r.tcp_pos_m >= np.array(cfg.fence_lower_m) - 1e-3)
    assert np.all(r.tcp_pos_m <= np.array(cfg.fence_upper_m) + 1e-3)
    assert r.tcp_speed_mps.max() <= MAX_JOG_SPEED_MPS


def test_an_infeasible_ik_problem_holds_the_arm_where_it_is(monkeypatch):
    cell = Cell()
    ctrl = JogController(cell)
    for k in range(30):
        ctrl.command(Command.Y_PLUS, k * 0.01)
        ctrl.step(0.01)
    q_before = ctrl.q.copy()
    monkeypatch.setattr(ctrl, "_solve", lambda *a: None)  # as if daqp found no solution
    ctrl.command(Command.Y_PLUS, 0.30)
    q = ctrl.step(0.01)
    np.testing.assert_array_equal(q, q_before)
    assert ctrl.status in (JogStatus.JOINT_BOUND, JogStatus.COLLISION)
    assert not ctrl.moving  # the twist is zeroed: the next feasible tick starts from rest
    p, _ = ctrl.commanded_tcp_pose()
    np.testing.assert_allclose(
        ctrl.target_pose()[0], p, atol=1e-12
    )  # target pulled back: no wind-up


def test_a_start_outside_the_fence_does_not_jump_onto_it():
    cell = Cell()  # home TCP x = 0.602, outside a fence that ends at x = 0.55
    ctrl = JogController(
        cell, JogConfig(fence_lower_m=(0.30, -0.45, 0.27), fence_upper_m=(0.55, 0.45, 0.80))
    )
    q0 = ctrl.q.copy()
    for k in range(50):
        ctrl.command(Command.Y_PLUS, k * 0.01)
        q = ctrl.step(0.01)
        assert np.abs(q - q0).max() < 0.05
        q0 = q
    assert ctrl.target_pose()[0][0] == pytest.approx(0.602, abs=1e-3)  # x held, not snapped to 0.55
    for k in range(50, 200):
        ctrl.command(Command.X_MINUS, k * 0.01)
        ctrl.step(0.01)
    assert ctrl.target_pose()[0][0] < 0.55  # moving back in is allowed
