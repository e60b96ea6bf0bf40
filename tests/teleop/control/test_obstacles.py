"""teleop.control.obstacles: the boxes are obstacles for the jogging controller.

Before: a Z- jog onto box_medium pressed it into the table with 264 N (0.10 m/s) to 294 N
(0.25 m/s) of contact force and reported COLLISION only; now the cup stops above the box (BOX).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from teleop.commands.command import Command
from teleop.control.config import JogConfig, JogMode
from teleop.control.controller import JogController
from teleop.control.loop import ControlLoop
from teleop.control.status import JogStatus
from teleop.sim.cell import Cell


def _jog(loop: ControlLoop, steps: list[tuple[Command, float]]):
    """Run the steps; the largest contact normal force [N] and the statuses seen during Z-."""
    cell, ctrl = loop.cell, loop.controller
    m, d = cell.model, cell.data
    f6 = np.zeros(6)
    fmax, seen = 0.0, set()
    for cmd, dur in steps:
        loop.command(cmd, loop.s)
        for _ in range(round(dur / 0.01)):
            loop.tick()
            seen.add(ctrl.status)
            if cmd is Command.Z_MINUS:
                for i in range(d.ncon):
                    mujoco.mj_contactForce(m, d, i, f6)
                    fmax = max(fmax, abs(f6[0]))
    return fmax, seen


@pytest.mark.parametrize("speed", [0.10, 0.25])
def test_a_z_minus_jog_onto_a_box_stops_above_it_with_status_box(speed):
    cell = Cell()
    ctrl = JogController(cell, JogConfig(mode=JogMode.LATCHED, linear_speed_mps=speed))
    force, seen = _jog(ControlLoop(ctrl, cell), [(Command.Z_MINUS, 3.0)])
    # 3 N: the box's own weight on its table contacts; before: 264 N / 294 N
    assert force < 10.0
    assert JogStatus.BOX in seen and ctrl.obstacle_box == "box_medium"
    gap = cell.suction_on()
    assert gap, gap.reason  # stopped within the 4 mm grip gap: a stopped cup can still grip


def test_a_held_box_joins_the_collision_model_and_stops_on_the_table():
    cell = Cell()
    ctrl = JogController(cell, JogConfig(mode=JogMode.LATCHED))
    loop = ControlLoop(ctrl, cell)
    _jog(loop, [(Command.Z_MINUS, 3.0), (Command.VACUUM_ON, 0.1)])
    assert cell.attached() == "box_medium"
    z0 = cell.box_positions()["box_medium"][2]
    # the held box sits on the table: jogging down again must not push it in
    force, seen = _jog(loop, [(Command.Z_MINUS, 1.0)])
    assert JogStatus.COLLISION in seen and ctrl.obstacle_box == "box_medium"
    assert force < 10.0
    assert cell.box_positions()["box_medium"][2] > z0 - 0.001
    # and it lifts free
    _jog(loop, [(Command.Z_PLUS, 0.5)])
    assert cell.box_positions()["box_medium"][2] > z0 + 0.01
