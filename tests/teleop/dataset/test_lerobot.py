"""Episodes → a LeRobot v3.0 dataset: every required key and dtype (tests/support/lerobot_format),
and the round trip: the dataset's actions, replayed through a fresh cell of the same robot, give
the recorded TCP path within 1 mm."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from teleop.commands.script import parse_command_script
from teleop.control.loop import ControlLoop
from teleop.control.script_runner import PICK_AND_PLACE_SCRIPT, arrivals
from teleop.dataset.episode import Episode, EpisodeError, episode_from_trace

pytest.importorskip("pyarrow", reason="the [dataset] extra (pyarrow) is not installed")

from teleop.dataset.lerobot import DatasetError, read_frames, write_lerobot_dataset  # noqa: E402
from teleop.dataset.replay import replay_actions  # noqa: E402
from tests.support.lerobot_format import check_lerobot_v3  # noqa: E402

REPLAY_TOLERANCE_M = 1e-3


def scripted_episode(script: str, robot: str = "irb140", task: str = "pick and place") -> Episode:
    """A command script through the control loop, as an episode (spots: the commands' gestures
    stand in for a spotter's)."""
    from teleop.build import build_cell

    cell, ctrl = build_cell(robot)
    loop = ControlLoop(ctrl, cell)
    entries = parse_command_script(script)
    end = sum(e.duration_s for e in entries)
    spots = []
    for t, _, cmd in arrivals(entries, with_none=True):
        loop.run_until(t)
        loop.command(cmd, t)
        if not spots or spots[-1][1] != cmd.label:
            spots.append((t, cmd.label))
    loop.run_until(end)
    return episode_from_trace(
        loop.trace(),
        robot=cell.robot.name,
        joint_names=cell.robot.joints,
        task=task,
        period_s=loop.control_period_s,
        spots=spots,
        meta={"source": "test", "script": script},
    )


@pytest.fixture(scope="module")
def pick_place() -> Episode:
    return scripted_episode(PICK_AND_PLACE_SCRIPT)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory, pick_place):
    short = scripted_episode("Y- 0.5; RZ+ 0.4; STOP 0.6", task="jog")
    root = tmp_path_factory.mktemp("ds") / "ds"
    summary = write_lerobot_dataset([pick_place, short, pick_place], root)
    return root, summary, [pick_place, short, pick_place]


def test_the_dataset_has_every_key_and_dtype_of_the_v3_layout(dataset):
    root, summary, eps = dataset
    info = check_lerobot_v3(root)
    assert info["robot_type"] == "irb140" and info["fps"] == 100
    assert info["total_episodes"] == 3 and info["total_tasks"] == 2
    assert info["total_frames"] == sum(len(e) for e in eps) == summary.frames
    assert info["features"]["observation.state"]["shape"] == [7]  # 6 joints and the suction
    assert info["features"]["action"]["names"][-1] == "suction"
    extras = json.loads((root / "meta" / "teleop.json").read_text())
    assert "Z+" in extras["teleop.command"] and extras["teleop.gesture_none"] == -1


def test_frames_are_the_state_before_each_tick_and_the_tick_s_action(dataset, pick_place):
    root, _, _ = dataset
    f = read_frames(root, 0)
    n = len(pick_place)
    assert f["observation.state"].shape == (n, 7) and f["action"].shape == (n, 7)
    np.testing.assert_allclose(f["observation.state"][0, :6], pick_place.start_q_rad, atol=1e-6)
    np.testing.assert_allclose(f["observation.state"][1:, :6], pick_place.q_rad[:-1], atol=1e-6)
    np.testing.assert_allclose(f["action"][:, :6], pick_place.q_target_rad, atol=1e-6)
    np.testing.assert_allclose(f["teleop.tcp_twist"], pick_place.twist, atol=1e-6)
    # the suction: held in the middle of the task, its action one frame before its observation
    grip = int(np.argmax(f["action"][:, 6] > 0.5))
    assert (
        0 < grip
        and f["observation.state"][grip, 6] == 0
        and f["observation.state"][grip + 1, 6] == 1
    )
    assert 0.2 < f["action"][:, 6].mean() < 0.8
    assert f["task_index"][0] == 0 and read_frames(root, 1)["task_index"][0] == 1


@pytest.mark.parametrize(
    "robot, script",
    [
        ("irb140", PICK_AND_PLACE_SCRIPT),
        ("panda", "X+ 0.6; Z- 0.5; RY+ 0.4; STOP 0.6"),  # 7 joints
    ],
)
def test_the_actions_replayed_through_a_fresh_cell_give_the_recorded_tcp_path(
    tmp_path, robot, script, pick_place
):
    ep = pick_place if robot == "irb140" else scripted_episode(script, robot)
    root = tmp_path / "ds"
    write_lerobot_dataset([ep], root)
    info = check_lerobot_v3(root)
    f = read_frames(root, 0)
    tcp = replay_actions(f["action"], info["robot_type"], period_s=1.0 / info["fps"])
    # the TCP after frame k's action is the observation of frame k + 1 (and the recorded path)
    err = np.linalg.norm(tcp[:-1] - f["observation.tcp_pose"][1:, :3], axis=1)
    assert err.max() < REPLAY_TOLERANCE_M, err.max()
    assert np.linalg.norm(tcp - ep.tcp_pos_m, axis=1).max() < REPLAY_TOLERANCE_M
    assert np.ptp(ep.tcp_pos_m, axis=0).max() > 0.04  # the arm did move


def test_an_episode_file_round_trips(tmp_path, pick_place):
    path = pick_place.save(tmp_path / "ep.npz")
    back = Episode.load(path)
    for name in ("t_s", "q_rad", "qd_rad_s", "q_target_rad", "twist", "tcp_pos_m", "holding"):
        np.testing.assert_array_equal(getattr(back, name), getattr(pick_place, name))
    assert back.command == pick_place.command and back.gesture == pick_place.gesture
    assert back.status == pick_place.status and back.meta == pick_place.meta
    assert back.joint_names == pick_place.joint_names and back.robot == "irb140"
    assert {"Z-", "STOP", "Y+", "X-"} <= set(back.gesture) and back.gesture[0] == "Z-"


def test_bad_inputs_are_refused_naming_the_problem(tmp_path, pick_place):
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(EpisodeError, match="junk.npz: not a readable episode file"):
        Episode.load(tmp_path / "junk.npz")
    os.mkfifo(tmp_path / "pipe.npz")
    with pytest.raises(EpisodeError, match=r"pipe\.npz: is not a regular file"):
        Episode.load(tmp_path / "pipe.npz")
    np.savez(tmp_path / "deep.npz", meta=np.array("[" * 100_000))
    with pytest.raises(EpisodeError, match=r"deep\.npz: meta is not JSON \(nested too deeply\)"):
        Episode.load(tmp_path / "deep.npz")
    np.savez(tmp_path / "other.npz", meta=np.array('{"format": "x"}'))
    with pytest.raises(EpisodeError, match="not a glove-teleop episode file"):
        Episode.load(tmp_path / "other.npz")
    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("x")
    with pytest.raises(DatasetError, match="not an empty folder"):
        write_lerobot_dataset([pick_place], full)
    panda = scripted_episode("X+ 0.2", "panda")
    with pytest.raises(DatasetError, match="a dataset holds one robot"):
        write_lerobot_dataset([pick_place, panda], tmp_path / "mixed")
