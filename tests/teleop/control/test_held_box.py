"""teleop.control.held_box: while a box is held, the IK keeps it clear of the static cell.

With the BoxObstacles slowdown removed (``controller.boxes = None``), a held box jogged down onto
the table at 0.10 m/s is stopped by the IK constraint alone. Stated tolerance: one control tick of
travel at the commanded speed (0.99 mm): the limit sees a pair only inside its detection distance
(0.5 mm), and mink bounds the approach by ``gain · (d − d_min) / dt`` per step, so the tick that
enters the detection zone may still carry the box up to one tick's travel past the minimum
distance; from then on the QP forbids any approach. Without the held box in the IK the same jog
presses it ~10.6 mm into the table (printed with pytest -s).
"""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.commands.command import Command
from teleop.control.config import JogConfig, JogMode
from teleop.control.controller import JogController
from teleop.control.held_box import HELD_BOX_MIN_DISTANCE_M
from teleop.control.loop import ControlLoop
from teleop.control.status import JogStatus
from teleop.sim.arm_model import ArmModel
from teleop.sim.cell import Cell

DT_S = 0.01


def _run(loop: ControlLoop, cmd: Command, dur_s: float, each=None) -> None:
    loop.command(cmd, loop.s)
    for _ in range(round(dur_s / DT_S)):
        loop.tick()
        if each is not None:
            each()


def _lower_held_box(arm: ArmModel | None, *, hold: bool = True):
    """Grip box_medium, lift it, then, without the box slowdown, jog down for 1.5 s. The held
    box's distance to the table top per tick in the IK model (at the commanded joints) and in
    the cell, the statuses, and the commanded joints."""
    cell = Cell()
    ctrl = JogController(cell, JogConfig(mode=JogMode.LATCHED), arm=arm)
    loop = ControlLoop(ctrl, cell)
    _run(loop, Command.Z_MINUS, 3.0)
    if hold:
        _run(loop, Command.VACUUM_ON, 0.1)
        assert cell.attached() == "box_medium"
    _run(loop, Command.Z_PLUS, 0.6)
    _run(loop, Command.STOP, 0.8)
    ctrl.boxes = None  # the slowdown out of the way: only the IK constraint is left
    m, d = cell.model, cell.data
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "box_medium_geom")
    table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
    ik_d, cell_d, status, qs = [], [], [], []

    def each() -> None:
        ik_d.append(ctrl.held_box.distance(ctrl.q, 1.0))
        cell_d.append(mujoco.mj_geomDistance(m, d, box, table, 1.0, None))
        status.append(ctrl.status)
        qs.append(ctrl.q.copy())

    _run(loop, Command.Z_MINUS, 1.5, each)
    return ctrl, np.array(ik_d), np.array(cell_d), status, np.array(qs)


def test_a_held_box_jogged_onto_the_table_is_stopped_by_the_ik_constraint():
    ctrl, ik_d, cell_d, status, _ = _lower_held_box(None)
    lim = ctrl.held_box.limit
    assert lim is not None and lim.minimum_distance_from_collisions == HELD_BOX_MIN_DISTANCE_M
    tol = ctrl.commanded_speed_mps * DT_S  # one tick of travel, see the module docstring
    print(  # the figures of docs/safety.md (pytest -s)
        f"\nheld box lowest above the table: {ik_d.min() * 1e3:.2f} mm in the IK model, "
        f"{cell_d.min() * 1e3:.2f} mm in the cell "
        f"(bound {(HELD_BOX_MIN_DISTANCE_M - tol) * 1e3:.2f} mm)"
    )
    assert ik_d.min() >= HELD_BOX_MIN_DISTANCE_M - tol
    assert cell_d.min() >= HELD_BOX_MIN_DISTANCE_M - tol - 0.0005  # + the servos' and weld's give
    assert ik_d[-1] < 0.001  # it did come down to the table ...
    assert np.ptp(ik_d[-50:]) < 1e-4  # ... and stays there for the last 0.5 s of the jog
    # each time the jog ramps up again the IK misses its target and the controller halts
    assert JogStatus.COLLISION in status


def test_without_the_held_box_in_the_ik_the_same_jog_presses_it_into_the_table():
    _, _, cell_d, _, _ = _lower_held_box(ArmModel(held_box=False))
    print(f"\nwithout the held box in the IK: {-cell_d.min() * 1e3:.1f} mm into the table")
    assert cell_d.min() < -0.005


def test_with_nothing_held_the_same_jog_is_unchanged():
    _, _, _, status_a, q_a = _lower_held_box(None, hold=False)
    _, _, _, status_b, q_b = _lower_held_box(ArmModel(held_box=False), hold=False)
    np.testing.assert_array_equal(q_a, q_b)
    assert status_a == status_b
