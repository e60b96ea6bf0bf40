"""``run --episode``, ``demo --episode/--episodes/--dataset`` and ``export --format lerobot``: the
files, the dataset's layout (tests/support/lerobot_format), and bad input (exit 2, one line)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from teleop.cli.main import main
from teleop.dataset.episode import Episode

pytest.importorskip("pyarrow", reason="the [dataset] extra (pyarrow) is not installed")

from tests.support.lerobot_format import check_lerobot_v3  # noqa: E402


@pytest.fixture(scope="module")
def run_episode(tmp_path_factory, small_spotter_files):
    """The default simulated operator (X+ with the button, then STOP) as an episode file."""
    d = tmp_path_factory.mktemp("episode")
    path = d / "run.npz"
    argv = ["run", "--glove", "sim", "--model", str(small_spotter_files["model"])]
    assert main([*argv, "--episode", str(path), "--quiet"]) == 0
    return path


def test_run_writes_its_episode(run_episode):
    ep = Episode.load(run_episode)
    assert ep.robot == "irb140" and len(ep) > 100 and ep.meta["source"] == "run"
    assert ep.q_target_rad.shape == (len(ep), 6) and ep.period_s == 0.01
    assert ep.start_tcp_pos_m.shape == (3,) and not ep.holding.any()


def test_export_writes_a_lerobot_v3_dataset(run_episode, tmp_path, capsys):
    out = tmp_path / "ds"
    rc = main(["export", "--format", "lerobot", str(out), str(run_episode), str(run_episode)])
    assert rc == 0
    text = capsys.readouterr().out
    assert f"wrote {out} (LeRobot v3.0): 2 episode(s)" in text and "at 100 fps" in text
    info = check_lerobot_v3(out)
    assert info["total_episodes"] == 2 and info["robot_type"] == "irb140"
    extras = json.loads((out / "meta" / "teleop.json").read_text())
    assert extras["sources"] == [str(run_episode)] * 2


def test_export_task_replaces_each_episode_s_task(run_episode, tmp_path):
    out = tmp_path / "ds"
    argv = ["export", "--format", "lerobot", str(out), str(run_episode), "--task", "jog along x"]
    assert main([*argv, "--json", str(tmp_path / "s.json")]) == 0
    assert json.loads((tmp_path / "s.json").read_text())["tasks"] == ["jog along x"]


@pytest.mark.parametrize(
    "argv, says",
    [
        (["export", "--format", "lerobot", "{d}/ds", "{d}/none.npz"], "no such file"),
        (["export", "--format", "lerobot", "{d}/ds", "{d}/junk.npz"], "not a readable episode"),
        (["export", "--format", "lerobot", "{d}/full", "{d}/junk.npz"], "not an empty folder"),
        (
            ["demo", "--out", "{d}/o", "--episode", "{d}/e.npz", "--episodes", "2"],
            "for one session",
        ),
        (["demo", "--out", "{d}/o", "--dataset", "{d}/full"], "not an empty folder"),
        (["demo", "--out", "{d}/o", "--episodes", "2", "--video", "{d}/v.mp4"], "for one session"),
        (["demo", "--out", "{d}/o", "--episodes", "2", "--serve"], "--serve is for one session"),
        (["demo", "--out", "{d}/o", "--episode", "{d}/e.txt"], "expected a .npz episode file"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, says):
    (tmp_path / "junk.npz").write_bytes(b"junk")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    assert main([a.format(d=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and "\n" not in err


def test_help_names_the_format_and_the_options(capsys):
    with pytest.raises(SystemExit):
        main(["export", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--format {lerobot}" in text and "LeRobotDataset v3.0" in text
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--episodes N" in text and "--dataset OUT" in text and "--episode FILE" in text


@pytest.mark.slow  # two demo sessions and a spotter's training: ~25 s, more on a loaded machine
def test_demo_episodes_dataset_is_v3_and_its_actions_replay_the_recorded_path(tmp_path, capsys):
    from teleop.dataset.lerobot import read_frames
    from teleop.dataset.replay import replay_actions

    out, ds = tmp_path / "out", tmp_path / "ds"
    argv = ["demo", "--out", str(out), "--task", "pick-place", "--episodes", "2", "--seed", "3"]
    assert main([*argv, "--dataset", str(ds), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "2 of 2 episodes succeeded" in text and "(LeRobot v3.0): 2 episode(s)" in text
    info = check_lerobot_v3(ds)
    doc = json.loads((out / "summary.json").read_text())
    assert doc["seeds"] == [3, 4] and doc["dataset"]["frames"] == info["total_frames"]
    assert (out / "episode-001.npz").is_file() and (out / "episode-001.rrd").is_file()
    for k in range(2):
        f = read_frames(ds, k)
        assert f["action"][:, -1].max() == 1.0  # the box was held
        tcp = replay_actions(f["action"], info["robot_type"])
        err = np.linalg.norm(tcp[:-1] - f["observation.tcp_pose"][1:, :3], axis=1)
        assert err.max() < 1e-3, err.max()


@pytest.mark.slow  # a demo session, 2 700 frames rendered: 28 s alone, 70 s on a loaded machine
def test_demo_dataset_camera_writes_one_video_frame_per_row(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="the [video] extra")
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "osmesa"), PYTHONPATH=str(root))
    env.pop("DISPLAY", None)
    ds = tmp_path / "ds"
    argv = ["demo", "--out", str(tmp_path / "o"), "--task", "poses", "--episodes", "1"]
    argv += ["--dataset", str(ds), "--dataset-camera", "overview"]
    argv += ["--dataset-camera-size", "160x128", "--quiet"]
    proc = subprocess.run(
        [sys.executable, "-m", "teleop.cli.main", *argv],
        capture_output=True, text=True, env=env, cwd=root, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    info = check_lerobot_v3(ds)
    key = "observation.images.overview"
    assert info["features"][key]["shape"] == [128, 160, 3]
    video = ds / "videos" / key / "chunk-000" / "file-000.mp4"
    frames, secs = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert frames == info["total_frames"] > 1000
    assert secs == pytest.approx(frames / 100, abs=0.05)
