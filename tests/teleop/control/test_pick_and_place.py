"""A scripted pick and place: suction lifts box_medium and leaves it on the tray."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np
import pytest

from teleop.commands.script import parse_command_script
from teleop.control.script_runner import PICK_AND_PLACE_SCRIPT, run_script
from teleop.sim.cell import Cell

# box_medium sits under the tool at home (its top 0.201 m below the cup); the tray is 0.30 m to the
# left (+y) and 0.122 m nearer the robot (-x). At 0.10 m/s with 0.2 m/s² ramps, a jog held
# T >= 0.5 s travels 0.10 * T.
ROBOT_CELL_MD = Path(__file__).resolve().parents[3] / "docs" / "robot-cell.md"


def documented_script() -> str:
    """The ``--commands`` of the pick-and-place ``glove-teleop jog`` line in docs/robot-cell.md."""
    lines = [
        line
        for line in ROBOT_CELL_MD.read_text(encoding="utf-8").splitlines()
        if re.match(r"glove-teleop jog --commands .*VACUUM_ON", line)
    ]
    assert len(lines) == 1, "docs/robot-cell.md: expected one pick-and-place jog line"
    argv = shlex.split(lines[0])
    return argv[argv.index("--commands") + 1]


def test_the_docs_quote_the_one_pick_and_place_script():
    # scripts/render_cell.py and scripts/regen_golden.py run PICK_AND_PLACE_SCRIPT
    from teleop.control.trajectory import Trajectory

    assert documented_script() == PICK_AND_PLACE_SCRIPT
    golden = Trajectory.load(ROBOT_CELL_MD.parents[1] / "tests" / "golden" / "pick_and_place.npz")
    assert parse_command_script(golden.script) == parse_command_script(PICK_AND_PLACE_SCRIPT)


@pytest.fixture(scope="module")
def picked():
    cell = Cell()  # the script as the docs print it, run as `glove-teleop jog` runs it
    run = run_script(parse_command_script(documented_script()), cell=cell)
    return cell, run


def test_the_box_ends_on_the_tray_within_a_centimetre(picked):
    cell, run = picked
    box = np.array(run.boxes_final["box_medium"][0])
    tray = cell.tray_position()
    assert np.linalg.norm(box[:2] - tray[:2]) < 0.01
    half_h = cell.model.geom("box_medium_geom").size[2]
    assert box[2] - half_h == pytest.approx(0.26, abs=2e-3)  # resting on the tray floor
    assert run.attached[-1] is None


def test_the_box_is_held_from_vacuum_on_to_vacuum_off(picked):
    _, run = picked
    held = [a == "box_medium" for a in run.attached]
    first, last = held.index(True), len(held) - 1 - held[::-1].index(True)
    assert all(held[first : last + 1])
    assert run.t_s[first] == pytest.approx(2.65 + 0.01, abs=0.011)
    assert run.t_s[last] == pytest.approx(2.65 + 1.5 + 3.0 + 1.22 + 1.38 + 0.6, abs=0.011)


def test_no_jump_when_the_weld_switches_on(picked):
    _, run = picked
    held = [a is not None for a in run.attached]
    k = held.index(True)
    jump = np.linalg.norm(run.box_pos_m["box_medium"][k] - run.box_pos_m["box_medium"][k - 1])
    assert jump < 1e-3


def test_the_other_boxes_stay_where_they_were(picked):
    cell, run = picked
    for name in ("box_small", "box_large"):
        np.testing.assert_allclose(run.box_pos_m[name][-1], run.box_pos_m[name][0], atol=1e-3)


def test_the_tcp_never_exceeds_the_jog_speed(picked):
    _, run = picked
    assert run.tcp_speed_mps.max() < 0.10 * 1.02
