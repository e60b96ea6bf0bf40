"""The simulated operator's decisions, driven by fake robot states (no spotter, no controller)."""

from __future__ import annotations

import numpy as np
import pytest

from glove.sim.simulated import population
from teleop.commands import Command, CommandMap
from teleop.control import JogStatus
from teleop.control.loop import TickState
from teleop.operator.operator import OperatorConfig, SimulatedOperator
from teleop.operator.perception import Perception
from teleop.operator.tasks import task_by_name
from teleop.operator.truth import decisions_per_sample
from teleop.sim.cell import Cell


@pytest.fixture(scope="module")
def cell():
    return Cell()


def _operator(cell, task="pick-place"):
    return SimulatedOperator(
        task_by_name(task),
        population([1], seed=0)[0],
        cell,
        CommandMap.paper(),
        seed=0,
        config=OperatorConfig(jog_speed_mps=0.05),
    )


def _drive(op, seconds, robot):
    """Run the operator for ``seconds``, feeding it a tick every 10 ms from ``robot(t, op)``."""
    t_tick = 0.0
    while op.glove.next_t_s < seconds:
        while t_tick < op.glove.next_t_s:
            t_tick += 0.01
            pos, cmd = robot(t_tick, op)
            op.listen(
                TickState(
                    round(t_tick / 0.01), t_tick, pos, op.start_quat_wxyz, JogStatus.OK, None, cmd
                )
            )
        next(op)


def _still(command=None):
    def robot(t, op):
        cmd = command(t, op) if command else (op.intents[-1][1] if op.intents else Command.NONE)
        return op.start_pos_m.copy(), cmd

    return robot


def test_the_delay_is_a_trait_of_the_person(cell):
    a, b = _operator(cell), _operator(cell)
    assert 0.2 <= a.reaction_s <= 0.3 and a.reaction_s == b.reaction_s


def test_it_rests_then_shows_stop_then_jogs_down_with_the_button(cell):
    op = _operator(cell)
    _drive(op, 0.3, _still())
    assert op.glove.shown == (None, False)
    _drive(op, 0.9, _still())
    assert op.glove.shown[0] == "G1"
    _drive(op, 2.5, _still())
    # over the box already (the TCP is 2 mm off): descend is Z-, G7 with the button pressed
    assert op.glove.shown == ("G7", True)
    assert op.intents[-1][1] is Command.Z_MINUS
    assert op.corrections == 0


def test_an_unasked_command_is_noticed_after_the_delay_and_stopped(cell):
    op = _operator(cell)

    def x_plus_after_2s(t, op):
        return Command.X_PLUS if t > 2.0 else (op.intents[-1][1] if op.intents else Command.NONE)

    _drive(op, 2.0 + op.reaction_s - 0.03, _still(x_plus_after_2s))
    assert op.corrections == 0
    _drive(op, 2.0 + op.reaction_s + 0.1, _still(x_plus_after_2s))
    assert op.corrections == 1
    assert "X+ was not asked for" in op.events[-1].text
    assert op.glove.shown[0] == "G1"


def test_a_gesture_that_brings_no_reaction_is_reissued(cell):
    op = _operator(cell)
    _drive(op, 4.0, _still(lambda t, op: Command.NONE))
    assert op.corrections >= 1
    assert any("brought no reaction" in e.text for e in op.events)
    _drive(op, 7.0, _still(lambda t, op: Command.NONE))
    assert op.intents[-1][1] in (Command.Z_MINUS, Command.STOP)  # re-issued after the stop


def test_it_shows_stop_before_the_goal_anticipating_delay_and_braking(cell):
    op = _operator(cell)
    z = {"z": float(op.start_pos_m[2]), "t": 0.0, "stop_z": None}
    target = op.scene.point("box_medium.top", op.start_pos_m, op.start_pos_m)[2] - 0.009

    def robot(t, op):
        # a robot that starts moving 0.5 s after a Z- is shown and stops 0.4 s after STOP
        recent = [c for ts, c in op.intents if ts <= t - 0.5]
        cmd = recent[-1] if recent else Command.NONE
        moving = cmd is Command.Z_MINUS or (
            cmd is Command.STOP
            and any(c is Command.Z_MINUS for ts, c in op.intents if ts > t - 0.9)
        )
        if moving:
            z["z"] -= 0.05 * (t - z["t"])
        z["t"] = t
        if op.intents and op.intents[-1][1] is Command.STOP and z["stop_z"] is None and t > 2:
            z["stop_z"] = z["z"]
        pos = op.start_pos_m.copy()
        pos[2] = z["z"]
        return pos, cmd

    _drive(op, 8.0, robot)
    assert z["stop_z"] is not None
    assert z["stop_z"] - target > 0.005  # STOP shown well before the goal
    assert abs(z["z"] - target) < 0.03  # and the arm stopped near it


def test_perception_sees_the_robot_through_the_delay():
    p = Perception(0.25)
    for k in range(1, 101):
        t = k * 0.01
        p(
            TickState(
                round(t / 0.01),
                t,
                np.array([0.1 * t, 0.0, 0.0]),
                np.array([1.0, 0, 0, 0]),
                None,
                None,
                Command.NONE,
            )
        )
    seen = p.seen(1.0)
    assert seen is not None and seen.s == pytest.approx(0.75)
    np.testing.assert_allclose(p.velocity(1.0), [0.1, 0.0, 0.0], atol=1e-9)
    assert p.seen(0.2) is None


def test_decisions_per_sample_holds_each_change():
    spots = [(0.0, None), (0.03, "G2"), (0.09, None)]
    t = np.array([0.0, 0.015, 0.03, 0.045, 0.09, 0.105])
    assert decisions_per_sample(t, spots) == [None, None, "G2", "G2", None, None]
