"""Suction: grip only a box under the cup, keep its pose at activation, release lets it fall."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from teleop.errors import TeleopError
from teleop.sim.cell import Cell
from teleop.sim.suction import SuctionConfig, relative_pose


def _put_box_under_cup(
    cell: Cell, name: str, gap_m: float, tilt_deg: float = 0.0, dx_m: float = 0.0
) -> None:
    """Place box ``name`` (free joint) so its top face is ``gap_m`` below the cup face."""
    pos, _ = cell.tcp_pose()
    half = cell.model.geom(f"{name}_geom").size
    adr = cell.model.jnt_qposadr[cell.model.joint(f"{name}_free").id]
    quat = np.array(
        [math.cos(math.radians(tilt_deg) / 2), math.sin(math.radians(tilt_deg) / 2), 0.0, 0.0]
    )
    cell.data.qpos[adr : adr + 3] = [pos[0] + dx_m, pos[1], pos[2] - gap_m - half[2]]
    cell.data.qpos[adr + 3 : adr + 7] = quat
    cell.data.qvel[cell.model.jnt_dofadr[cell.model.joint(f"{name}_free").id] :][:6] = 0.0
    mujoco.mj_forward(cell.model, cell.data)


@pytest.fixture
def cell() -> Cell:
    c = Cell()
    c.model.opt.gravity[:] = 0.0  # boxes placed in mid-air stay put until gripped
    return c


def test_vacuum_on_with_nothing_under_the_cup_grips_nothing_and_says_why(cell):
    result = cell.suction_on()
    assert not result and result.box is None
    assert "nothing to grip" in result.reason and "mm from the cup" in result.reason
    assert cell.attached() is None
    assert not np.any(cell.data.eq_active)


def test_vacuum_on_grips_the_box_touching_the_cup(cell):
    _put_box_under_cup(cell, "box_small", gap_m=0.0)
    result = cell.suction_on()
    assert result and result.box == "box_small"
    assert cell.attached() == "box_small"


def test_vacuum_on_grips_within_a_few_millimetres_but_not_further(cell):
    _put_box_under_cup(cell, "box_small", gap_m=0.003)
    assert cell.suction_on().box == "box_small"
    cell.suction_off()
    _put_box_under_cup(cell, "box_small", gap_m=0.010)
    result = cell.suction_on()
    assert not result and "10.0 mm from the cup" in result.reason


def test_a_tilted_box_is_not_gripped(cell):
    _put_box_under_cup(cell, "box_small", gap_m=0.0, tilt_deg=30.0)
    result = cell.suction_on()
    assert not result and "off the face normal" in result.reason


def test_the_cup_must_be_over_the_face(cell):
    # the cup rim (3 cm radius) still touches the box, but its centre is off the 2.5 cm half-width
    # face
    _put_box_under_cup(cell, "box_small", gap_m=0.0, dx_m=0.04)
    result = cell.suction_on()
    assert not result and "not over the box face" in result.reason


def test_the_weld_keeps_the_pose_of_the_moment_of_gripping(cell):
    _put_box_under_cup(cell, "box_medium", gap_m=0.002)
    before = cell.box_poses()["box_medium"][0]
    rel_before = relative_pose(
        cell.data, cell.model.body("tool").id, cell.model.body("box_medium").id
    )
    assert cell.suction_on()
    cell.step(50)
    after = cell.box_poses()["box_medium"][0]
    assert np.linalg.norm(after - before) < 1e-4  # no snap to the compiled relative pose
    eq = cell.model.equality("suction_box_medium").id
    np.testing.assert_allclose(cell.model.eq_data[eq, 3:6], rel_before[0], atol=1e-12)
    np.testing.assert_allclose(cell.model.eq_data[eq, 6:10], rel_before[1], atol=1e-12)


def test_a_gripped_box_follows_the_tool_and_falls_when_released():
    cell = Cell()
    cell.step(250)  # boxes settle on the table under gravity
    # lower the tool onto box_medium, which sits under the tool at home, by moving the target joints
    from teleop.commands.command import Command
    from teleop.control.controller import JogController

    ctrl = JogController(cell)
    t = 0.0
    while cell.suction.candidate()[0] is None and t < 5.0:
        ctrl.command(Command.Z_MINUS, t)
        cell.set_arm_target(ctrl.step(0.01))
        cell.step(5)
        t += 0.01
    assert cell.suction_on().box == "box_medium"
    z0 = cell.box_poses()["box_medium"][0][2]
    for _ in range(200):  # reverse (1 s to go from 0.1 m/s down to 0.1 m/s up) and lift for 1 s
        ctrl.command(Command.Z_PLUS, t)
        cell.set_arm_target(ctrl.step(0.01))
        cell.step(5)
        t += 0.01
    for _ in range(60):
        ctrl.command(Command.STOP, t)
        cell.set_arm_target(ctrl.step(0.01))
        cell.step(5)
        t += 0.01
    lifted = cell.box_poses()["box_medium"][0][2]
    assert lifted > z0 + 0.08
    assert cell.suction_off() == "box_medium"
    assert cell.attached() is None
    cell.step(500)
    assert cell.box_poses()["box_medium"][0][2] == pytest.approx(
        0.28, abs=2e-3
    )  # back on the table


def test_release_with_nothing_held_returns_none(cell):
    assert cell.suction_off() is None


def test_suction_config_validates():
    with pytest.raises(TeleopError, match="max_gap_m"):
        SuctionConfig(max_gap_m=-0.001)
    with pytest.raises(TeleopError, match="max_tilt_rad"):
        SuctionConfig(max_tilt_rad=0.0)
