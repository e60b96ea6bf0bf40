"""``glove-teleop export --format lerobot OUT RUN...``: episodes as a LeRobot v3.0 dataset."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from teleop.cli import common
from teleop.cli.common import UsageError

if TYPE_CHECKING:  # pragma: no cover
    from teleop.dataset.camera_frames import DatasetCamera
    from teleop.dataset.lerobot import DatasetSummary
    from teleop.sim.robot import RobotSpec

HELP = "episodes (run/demo --episode files) as a LeRobot v3.0 dataset (parquet + meta/)"
DESCRIPTION = (
    "Writes the episodes RUN... (files written by 'run --episode FILE' or 'demo --episode FILE', "
    "or the episode-NNN.npz files of 'demo --episodes N') as one LeRobot dataset, format v3.0, in "
    "folder OUT (new or empty): meta/info.json, meta/stats.json, meta/tasks.parquet, "
    "meta/episodes/chunk-000/file-000.parquet, data/chunk-000/file-000.parquet (one row per "
    "100 Hz control tick: observation.state = joint angles and suction, action = the joint "
    "targets sent to the servos and suction; docs/datasets.md). The episodes must be of one "
    "robot. --camera NAME adds the model camera's frames, rendered from each episode by "
    "replaying its actions through a fresh cell (OSMesa), one per row at 100 fps, as "
    "videos/observation.images.NAME/chunk-000/file-000.mp4 (needs pip install "
    "'glove-teleop[video]'). Needs pyarrow: pip install 'glove-teleop[dataset]'."
)

FORMATS = ("lerobot",)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--format",
        choices=FORMATS,
        required=True,
        help="the dataset format: lerobot (LeRobotDataset v3.0)",
    )
    parser.add_argument("out", type=Path, metavar="OUT", help="the dataset folder (new or empty)")
    parser.add_argument(
        "runs", type=Path, nargs="+", metavar="RUN", help="episode files (.npz), in order"
    )
    parser.add_argument(
        "--task",
        metavar="TEXT",
        help="the task of every episode, in words (default: each episode's own)",
    )
    add_camera_arguments(parser, "--camera")
    common.add_common(parser, json_out=True)


def add_camera_arguments(parser: argparse.ArgumentParser, option: str) -> None:
    """``OPTION NAME`` and ``OPTION-size WxH``: a model camera's frames in the dataset."""
    parser.add_argument(
        option,
        metavar="NAME",
        help="add the frames of this model camera (e.g. overview) as the video feature "
        "observation.images.NAME, one frame per row (needs pip install 'glove-teleop[video]')",
    )
    parser.add_argument(
        f"{option}-size",
        type=_camera_size,
        metavar="WxH",
        help=f"with {option}: the frame size in px, multiples of 16 (default "
        f"{DEFAULT_CAMERA_SIZE[0]}x{DEFAULT_CAMERA_SIZE[1]})",
    )


DEFAULT_CAMERA_SIZE = (320, 240)  # teleop.dataset.camera_frames.DEFAULT_CAMERA_SIZE (test_export)


def _camera_size(text: str) -> tuple[int, int]:
    from teleop.dataset.camera_frames import parse_camera_size

    try:
        return parse_camera_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def dataset_camera(
    name: str | None, size: tuple[int, int] | None, option: str
) -> DatasetCamera | None:
    """The camera of ``OPTION`` / ``OPTION-size``, or None; the ``video`` extra checked.

    Raises:
        UsageError: a size without a camera, a bad name, the extra missing (naming it).
    """
    if name is None:
        if size is not None:
            raise UsageError(f"{option}-size goes with {option} NAME")
        return None
    from teleop.dataset.camera_frames import DatasetCamera
    from teleop.dataset.episode import EpisodeError
    from teleop.sim.video import VideoError, require_encoder

    try:
        require_encoder()
    except VideoError as exc:
        raise UsageError(f"{option} {name}: {exc}") from None
    w, h = size or DEFAULT_CAMERA_SIZE
    try:
        return DatasetCamera(name, w, h)
    except EpisodeError as exc:
        raise UsageError(f"{option}: {exc}") from None


def check_dataset_camera(robot: RobotSpec | str | None, camera: DatasetCamera, option: str) -> None:
    """The camera exists in ``robot``'s cell and renders, before any work (exit 2 if not)."""
    from teleop.dataset.camera_frames import check_camera
    from teleop.sim.render import RenderError

    try:
        check_camera(robot, camera, render=True)
    except RenderError as exc:
        raise UsageError(f"{option} {camera.name}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    from teleop.cli import live

    live.prepare_offscreen(args)  # before mujoco is imported
    camera = dataset_camera(args.camera, args.camera_size, "--camera")
    from teleop.dataset.episode import Episode
    from teleop.dataset.lerobot import require_pyarrow, write_lerobot_dataset

    require_pyarrow()  # before any work: exit 2 naming the extra
    out: Path = args.out
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UsageError(f"{out}: exists and is not an empty folder")
    if not out.parent.is_dir() and out.parent != Path(""):
        raise UsageError(f"{out}: folder {out.parent} does not exist")
    for path in args.runs:
        if not path.is_file():
            raise UsageError(f"RUN {path}: no such file")
    episodes = [Episode.load(p) for p in args.runs]
    if args.task is not None:
        if not args.task.strip():
            raise UsageError("--task: expected some words")
        for ep in episodes:
            ep.task = args.task
    if camera is not None:
        check_dataset_camera(episodes[0].robot, camera, "--camera")
    progress = common.Progress(
        "export camera frames",
        total=len(episodes),
        unit="episodes",
        quiet=camera is None or args.quiet,
    )
    summary = write_lerobot_dataset(
        episodes,
        out,
        extras={"sources": [str(p) for p in args.runs]},
        camera=camera,
        progress=lambda k: progress.update(1, f"episode {k + 1}"),
    )
    progress.done()
    doc = {"format": "lerobot", "codebase_version": "v3.0", **summary.to_dict()}
    if args.json is not None:
        common.write_json(args.json, doc)
    print(dataset_line(summary))
    return 0


def dataset_line(summary: DatasetSummary) -> str:
    """The one-line report of a written dataset."""
    videos = "".join(
        f", video {key} {v['width']}x{v['height']} ({v['bytes'] / 1e6:.2f} MB)"
        for key, v in (summary.videos or {}).items()
    )
    return (
        f"wrote {summary.root} (LeRobot v3.0): {summary.episodes} episode(s), {summary.frames} "
        f"frames at {summary.fps} fps, {len(summary.tasks)} task(s){videos}, "
        f"{summary.bytes / 1e6:.2f} MB"
    )
