"""Camera frames in a LeRobot dataset: the video feature's layout (tests/support/lerobot_format),
the MP4 read back (one frame per row, the declared size, each frame the scene its row observes),
LeRobot's per-channel pixel statistics, and the refusals (no extra, a bad camera or size, a
replay that departs from its record: exit 2, no dataset left behind).

Rendering runs in a subprocess with ``MUJOCO_GL=osmesa`` (MuJoCo reads it once, at import), as
the other rendering tests do; those tests need the ``[video]`` extra and are ``slow``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from teleop.cli.main import main
from teleop.control.script_runner import PICK_AND_PLACE_SCRIPT
from teleop.dataset.camera_frames import DEFAULT_CAMERA_SIZE, DatasetCamera, PixelStats
from teleop.dataset.episode import EpisodeError

pytest.importorskip("pyarrow", reason="the [dataset] extra (pyarrow) is not installed")

from teleop.dataset.lerobot import QUANTILES  # noqa: E402
from tests.support.lerobot_format import check_lerobot_v3  # noqa: E402
from tests.teleop.dataset.test_lerobot import scripted_episode  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
W, H = 160, 128
KEY = "observation.images.overview"


def _env() -> dict[str, str]:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "osmesa"), PYTHONPATH=str(ROOT))
    env.pop("DISPLAY", None)
    return env


def _cli(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "teleop.cli.main", *argv],
        capture_output=True,
        text=True,
        env=_env(),
        cwd=ROOT,
        timeout=600,
    )


def _rc(argv: list[str]) -> int:
    """main's exit status, or argparse's (a bad option value exits 2 through SystemExit)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


# -- no rendering ---------------------------------------------------------------------------------
def test_pixel_statistics_are_numpy_s_over_every_pixel_per_channel():
    rng = np.random.default_rng(4)
    frames = [rng.integers(0, 256, size=(6, 5, 3), dtype=np.uint8) for _ in range(3)]
    frames[1][..., 2] = 7  # a constant channel in one frame
    acc = PixelStats()
    for f in frames:
        acc.add(f)
    got = acc.stats(QUANTILES)
    px = np.concatenate([f.reshape(-1, 3) for f in frames]).astype(np.float64) / 255.0
    assert got["count"].tolist() == [3]
    for name, want in (
        ("min", px.min(axis=0)),
        ("max", px.max(axis=0)),
        ("mean", px.mean(axis=0)),
        ("std", px.std(axis=0)),
        *((f"q{round(q * 100):02d}", np.quantile(px, q, axis=0)) for q in QUANTILES),
    ):
        assert got[name].shape == (3, 1, 1), name
        np.testing.assert_allclose(got[name].ravel(), want, rtol=1e-12, atol=1e-12, err_msg=name)


def test_a_camera_size_must_be_whole_macro_blocks():
    assert DatasetCamera("overview").key == KEY
    assert (DatasetCamera("overview").width, DatasetCamera("overview").height) == (320, 240)
    with pytest.raises(EpisodeError, match="camera width 100: expected a multiple of 16 px"):
        DatasetCamera("overview", 100, 240)


def test_the_parser_s_default_size_is_the_library_s():
    from teleop.cli import export

    assert export.DEFAULT_CAMERA_SIZE == DEFAULT_CAMERA_SIZE


@pytest.mark.parametrize(
    "argv, says",
    [
        (["--camera-size", "160x128"], "--camera-size goes with --camera NAME"),
        (["--camera", "overview", "--camera-size", "160x100"], "multiples of 16 px"),
        (["--camera", "overview", "--camera-size", "big"], "expected WIDTHxHEIGHT"),
    ],
)
def test_export_refuses_a_bad_camera_option_with_one_line(tmp_path, capsys, argv, says):
    ep = scripted_episode("X+ 0.1", task="jog").save(tmp_path / "ep.npz")
    rc = _rc(["export", "--format", "lerobot", str(tmp_path / "ds"), str(ep), *argv])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and says in err, err
    assert not (tmp_path / "ds").exists()


def test_an_unknown_camera_is_refused_naming_the_cameras(tmp_path, capsys):
    pytest.importorskip("imageio_ffmpeg", reason="the [video] extra is not installed")
    ep = scripted_episode("X+ 0.1", task="jog").save(tmp_path / "ep.npz")
    rc = main(["export", "--format", "lerobot", str(tmp_path / "ds"), str(ep), "--camera", "top"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert (
        "--camera top: no camera 'top' in the cell model of 'irb140'; cameras: ['overview']" in err
    )
    assert not (tmp_path / "ds").exists()


def test_camera_frames_without_the_video_extra_exit_2_naming_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails as if not installed
    ep = scripted_episode("X+ 0.1", task="jog").save(tmp_path / "ep.npz")
    for argv in (
        ["export", "--format", "lerobot", str(tmp_path / "ds"), str(ep), "--camera", "overview"],
        ["demo", "--out", str(tmp_path / "o"), "--dataset", str(tmp_path / "ds")]
        + ["--dataset-camera", "overview"],
    ):
        rc = main(argv)
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1, err
        assert "camera overview: writing MP4 video needs the optional extra 'video'" in err
        assert "glove-teleop[video]" in err
    assert not (tmp_path / "ds").exists() and not (tmp_path / "o").exists()


def test_demo_dataset_camera_goes_with_dataset(tmp_path, capsys):
    rc = main(["demo", "--out", str(tmp_path / "o"), "--dataset-camera", "overview"])
    err = capsys.readouterr().err
    assert rc == 2 and "--dataset-camera goes with --dataset OUT" in err
    assert not (tmp_path / "o").exists()


# -- rendered (OSMesa, imageio-ffmpeg) ---------------------------------------------------------
_REFERENCE = """
import sys
import numpy as np
from teleop.dataset.camera_frames import DatasetCamera, episode_frames
from teleop.dataset.episode import Episode
ep = Episode.load(sys.argv[1])
keep = [int(k) for k in sys.argv[3].split(",")]
frames = {k: f for k, f in enumerate(episode_frames(ep, DatasetCamera("overview", 160, 128)))
          if k in keep}
np.savez(sys.argv[2], **{str(k): f for k, f in frames.items()})
"""


@pytest.fixture(scope="module")
def video_dataset(tmp_path_factory):
    pytest.importorskip("imageio_ffmpeg", reason="the [video] extra is not installed")
    d = tmp_path_factory.mktemp("video_ds")
    eps = [
        scripted_episode("Y- 0.5; RZ+ 0.4; STOP 0.6", task="jog"),
        scripted_episode(PICK_AND_PLACE_SCRIPT),
    ]
    paths = [str(ep.save(d / f"ep{k}.npz")) for k, ep in enumerate(eps)]
    root = d / "ds"
    proc = _cli(
        "export", "--format", "lerobot", str(root), *paths, "--camera", "overview",
        "--camera-size", f"{W}x{H}", "--json", str(d / "export.json"), "--quiet",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return root, eps, paths, json.loads((d / "export.json").read_text()), proc.stdout


@pytest.mark.slow  # renders ~1300 frames through OSMesa: ~30 s, 85 s on the loaded machine
def test_the_video_feature_has_lerobot_s_keys_and_the_episodes_their_video_columns(video_dataset):
    import pyarrow.parquet as pq

    root, eps, _, doc, out = video_dataset
    info = check_lerobot_v3(root)
    ft = info["features"][KEY]
    assert ft["dtype"] == "video" and ft["shape"] == [H, W, 3]
    assert ft["names"] == ["height", "width", "channels"]
    assert ft["info"]["video.codec"] == "h264" and ft["info"]["video.pix_fmt"] == "yuv420p"
    assert ft["info"]["video.fps"] == info["fps"] == 100
    assert (
        info["video_path"] == "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
    )
    rows = pq.read_table(root / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    n0, n1 = len(eps[0]), len(eps[1])
    v = [{c: r[f"videos/{KEY}/{c}"] for c in ("chunk_index", "file_index")} for r in rows]
    assert v == [{"chunk_index": 0, "file_index": 0}] * 2  # both in one file, one after another
    assert rows[0][f"videos/{KEY}/from_timestamp"] == 0.0
    assert rows[0][f"videos/{KEY}/to_timestamp"] == pytest.approx(n0 / 100)
    assert rows[1][f"videos/{KEY}/from_timestamp"] == pytest.approx(n0 / 100)
    assert rows[1][f"videos/{KEY}/to_timestamp"] == pytest.approx((n0 + n1) / 100)
    assert np.asarray(rows[1][f"stats/{KEY}/mean"]).shape == (3, 1, 1)
    assert doc["videos"][KEY]["frames"] == n0 + n1 and doc["videos"][KEY]["files"] == 1
    assert f"video {KEY} {W}x{H}" in out
    assert not list(root.rglob("*partial*"))

    # the frames add a feature and change no column: the same data as a dataset without them
    from teleop.dataset.lerobot import read_frames, write_lerobot_dataset

    plain = write_lerobot_dataset(eps, root.parent / "plain").root
    with_frames, without = read_frames(root), read_frames(plain)
    assert set(with_frames) == set(without)
    for name, col in without.items():
        np.testing.assert_array_equal(with_frames[name], col, err_msg=name)


@pytest.mark.slow
def test_the_mp4_holds_one_frame_per_row_each_the_scene_its_row_observes(video_dataset, tmp_path):
    import imageio_ffmpeg

    root, eps, paths, _, _ = video_dataset
    video = root / "videos" / KEY / "chunk-000" / "file-000.mp4"
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = reader.__next__()
    assert tuple(meta["size"]) == (W, H) and meta["fps"] == pytest.approx(100)
    decoded = np.stack([np.frombuffer(b, np.uint8).reshape(H, W, 3) for b in reader])
    n0, n1 = len(eps[0]), len(eps[1])
    assert len(decoded) == n0 + n1  # one frame per dataset row
    # the pick-and-place episode's frames where the arm moves fastest, rendered on their own
    pp = eps[1]
    speed = np.linalg.norm(np.diff(pp.tcp_pos_m, axis=0), axis=1)
    ks = [int(k) for k in np.argsort(speed)[::-1][:400:100]] + [0, n1 - 1]
    ref_path = tmp_path / "ref.npz"
    proc = subprocess.run(
        [sys.executable, "-c", _REFERENCE, paths[1], str(ref_path), ",".join(map(str, ks))],
        capture_output=True, text=True, env=_env(), cwd=ROOT, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    with np.load(ref_path) as z:
        ref = {int(k): z[k].astype(np.float64) for k in z.files}
    for k, img in ref.items():
        err = np.abs(decoded[n0 + k] - img).mean()
        assert err < 3.0, (k, err)  # H.264 at its default quality: ~1 grey level
        for other in (k - 15, k + 15):  # the neighbours show the arm elsewhere
            if 0 <= other < n1 and k not in (0, n1 - 1):
                assert np.abs(decoded[n0 + other] - img).mean() > err, (k, other)
    # episode 1 starts where episode 0 did: the cell at home
    assert np.abs(decoded[0].astype(float) - decoded[n0]).mean() < 3.0
    assert np.abs(decoded[n0].astype(float) - decoded[n0 + n1 // 2]).mean() > 1.0


@pytest.mark.slow
def test_a_replay_that_departs_from_its_record_is_refused_and_leaves_no_dataset(tmp_path):
    pytest.importorskip("imageio_ffmpeg", reason="the [video] extra is not installed")
    ep = scripted_episode("Y- 0.5; STOP 0.2", task="jog")
    ep.q_rad = ep.q_rad.copy()
    ep.q_rad[20:, 0] += 0.01  # not what the actions give
    path = ep.save(tmp_path / "ep.npz")
    root = tmp_path / "ds"
    proc = _cli(
        "export", "--format", "lerobot", str(root), str(path), "--camera", "overview", "--quiet"
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "frame 21: the replay of the actions departs from the record" in proc.stderr
    assert not root.exists()
