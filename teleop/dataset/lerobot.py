"""Episodes as a LeRobot dataset, format v3.0 (``codebase_version`` ``"v3.0"``).

The layout, as LeRobot (huggingface/lerobot, ``src/lerobot/datasets``: ``utils.py``,
``dataset_metadata.py``, ``compute_stats.py``; docs ``lerobot-dataset-v3``) writes it::

    OUT/meta/info.json                              schema, fps, counts, path templates
    OUT/meta/stats.json                             per feature: min max mean std count q01..q99
    OUT/meta/tasks.parquet                          task (the index) -> task_index
    OUT/meta/episodes/chunk-000/file-000.parquet    one row per episode: length, tasks, offsets
    OUT/data/chunk-000/file-000.parquet             one row per frame, many episodes per file
    OUT/meta/teleop.json                            this project's extras (vocabularies, sources)
    OUT/videos/observation.images.CAM/chunk-000/file-000.mp4   with a camera: one frame per row

One frame per control tick (100 Hz, ``fps`` 100): the tick is where an action is applied, and
the glove's 66.7 Hz is not a whole number of frames per second, which ``fps`` must be. Frame ``k``
of an episode holds the robot at the start of tick ``k + 1`` (``observation.*``) and what that
tick did (``action``: the joint targets sent to the position servos, then the suction), so the
actions replayed through a fresh cell give the recorded TCP path. Camera frames are optional
(``camera``): the feature ``observation.images.<camera>`` (dtype ``video``), rendered from the
episode by replaying its actions (:mod:`teleop.dataset.camera_frames`), one frame per row at the
dataset's fps, the episodes one after another in MP4 files (H.264, needs the ``[video]`` extra);
without one ``video_path`` is null. Needs pyarrow (the ``[dataset]`` extra); docs/datasets.md has
the columns.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from glove.atomic import atomic_write
from glove.validation import loads_json, read_regular_file
from teleop.dataset.episode import Episode, EpisodeError

if TYPE_CHECKING:  # pragma: no cover
    from teleop.dataset.camera_frames import DatasetCamera

__all__ = [
    "CHUNKS_SIZE",
    "CODEBASE_VERSION",
    "DATA_FILES_SIZE_MB",
    "DATA_PATH",
    "EPISODES_PATH",
    "QUANTILES",
    "VIDEO_CODEC",
    "VIDEO_KEYFRAME_INTERVAL",
    "VIDEO_PATH",
    "DatasetSummary",
    "read_frames",
    "require_pyarrow",
    "write_lerobot_dataset",
]

CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000
"""Files per chunk folder (LeRobot's ``DEFAULT_CHUNK_SIZE``)."""
DATA_FILES_SIZE_MB = 100
"""A data file is closed when the next episode would take it past this (LeRobot's default)."""
VIDEO_FILES_SIZE_MB = 200
"""A video file is closed when it has passed this (LeRobot's default)."""
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
TASKS_PATH = "meta/tasks.parquet"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
"""LeRobot's ``DEFAULT_VIDEO_PATH``."""
VIDEO_CODEC = "h264"
"""The codec of the videos (x264, yuv420p), as ``video.codec`` names it."""
VIDEO_KEYFRAME_INTERVAL = 10
"""Frames between key frames: a reader seeking any frame decodes at most 9 others first."""
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
"""The quantiles of ``stats.json`` (``q01`` ... ``q99``), LeRobot's ``DEFAULT_QUANTILES``."""

_SCALAR = (1,)


class DatasetError(EpisodeError):
    """A dataset that cannot be written or read (and no pyarrow)."""


def require_pyarrow() -> Any:
    """The pyarrow module, or a DatasetError naming the extra to install."""
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401 - the submodule the writer uses
    except ImportError:
        raise DatasetError(
            "writing a LeRobot dataset needs pyarrow: pip install 'glove-teleop[dataset]'"
        ) from None
    return pyarrow


@dataclass(frozen=True)
class DatasetSummary:
    """What :func:`write_lerobot_dataset` wrote."""

    root: Path
    episodes: int
    frames: int
    tasks: list[str]
    fps: int
    bytes: int
    videos: dict[str, dict[str, Any]] | None = None
    """Per video feature: ``files``, ``frames``, ``bytes``, ``width``, ``height``."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "dataset": str(self.root),
            "episodes": self.episodes,
            "frames": self.frames,
            "tasks": list(self.tasks),
            "fps": self.fps,
            "bytes": self.bytes,
            "videos": self.videos,
        }


def _video_feature(camera: DatasetCamera, fps: int) -> dict[str, Any]:
    """A camera's feature, with the ``info`` block LeRobot's ``get_video_info`` writes."""
    return {
        "dtype": "video",
        "shape": [camera.height, camera.width, 3],
        "names": ["height", "width", "channels"],
        "info": {
            "video.height": camera.height,
            "video.width": camera.width,
            "video.codec": VIDEO_CODEC,
            "video.pix_fmt": "yuv420p",
            "video.is_depth_map": False,
            "video.fps": fps,
            "video.channels": 3,
            "has_audio": False,
        },
    }


def _features(ep: Episode) -> dict[str, dict[str, Any]]:
    joints = [f"{j}.pos" for j in ep.joint_names]
    vec = "float32"
    return {
        "observation.state": {
            "dtype": vec,
            "shape": [ep.n_joints + 1],
            "names": [*joints, "suction"],
        },
        "observation.velocity": {
            "dtype": vec,
            "shape": [ep.n_joints],
            "names": [f"{j}.vel" for j in ep.joint_names],
        },
        "observation.tcp_pose": {
            "dtype": vec,
            "shape": [7],
            "names": ["x", "y", "z", "qw", "qx", "qy", "qz"],
        },
        "action": {"dtype": vec, "shape": [ep.n_joints + 1], "names": [*joints, "suction"]},
        "teleop.tcp_twist": {
            "dtype": vec,
            "shape": [6],
            "names": ["vx", "vy", "vz", "wx", "wy", "wz"],
        },
        "teleop.command": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        "teleop.gesture": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        "teleop.status": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        # LeRobot's DEFAULT_FEATURES, last as LeRobotDatasetMetadata.create puts them
        "timestamp": {"dtype": "float32", "shape": list(_SCALAR), "names": None},
        "frame_index": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        "episode_index": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        "index": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
        "task_index": {"dtype": "int64", "shape": list(_SCALAR), "names": None},
    }


class _Vocab:
    def __init__(self, first: Sequence[str] = ()) -> None:
        self.names: list[str] = list(first)
        self._idx = {n: i for i, n in enumerate(self.names)}

    def index(self, values: Sequence[str | None]) -> NDArray[np.int64]:
        out = np.empty(len(values), dtype=np.int64)
        for k, v in enumerate(values):
            if v is None:
                out[k] = -1
                continue
            i = self._idx.get(v)
            if i is None:
                i = self._idx[v] = len(self.names)
                self.names.append(v)
            out[k] = i
        return out


def _columns(
    ep: Episode, episode_index: int, index0: int, task_index: int, vocabs: dict[str, _Vocab]
) -> dict[str, NDArray]:
    n = len(ep)
    obs = ep.observed()
    f32 = np.float32
    return {
        "observation.state": np.hstack((obs["q"], obs["holding"][:, None])).astype(f32),
        "observation.velocity": obs["qd"].astype(f32),
        "observation.tcp_pose": obs["tcp"].astype(f32),
        "action": ep.action().astype(f32),
        "teleop.tcp_twist": ep.twist.astype(f32),
        "teleop.command": vocabs["command"].index(ep.command),
        "teleop.gesture": vocabs["gesture"].index(ep.gesture),
        "teleop.status": vocabs["status"].index(ep.status),
        "timestamp": (np.arange(n) * ep.period_s).astype(f32),
        "frame_index": np.arange(n, dtype=np.int64),
        "episode_index": np.full(n, episode_index, dtype=np.int64),
        "index": np.arange(index0, index0 + n, dtype=np.int64),
        "task_index": np.full(n, task_index, dtype=np.int64),
    }


def _arrow_column(pa: Any, values: NDArray) -> Any:
    """A scalar column, or a fixed-size list column (LeRobot's ``Sequence(length=n)``)."""
    if values.ndim == 1:
        return pa.array(values)
    flat = pa.array(values.reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, values.shape[1])


def _stats(values: NDArray) -> dict[str, NDArray]:
    """LeRobot's per-dimension statistics of a column (frames along axis 0)."""
    x = values.reshape(len(values), -1).astype(np.float64)
    out: dict[str, NDArray] = {
        "min": x.min(axis=0),
        "max": x.max(axis=0),
        "mean": x.mean(axis=0),
        "std": x.std(axis=0),
        "count": np.array([len(x)], dtype=np.int64),
    }
    for q in QUANTILES:
        out[f"q{round(q * 100):02d}"] = np.quantile(x, q, axis=0)
    return out


def _stats_json(stats: dict[str, dict[str, NDArray]]) -> dict[str, dict[str, list]]:
    return {k: {s: v.tolist() for s, v in st.items()} for k, st in stats.items()}


def _pandas_index_metadata(index: str, columns: Sequence[tuple[str, str]]) -> bytes:
    """The ``pandas`` schema metadata that makes ``pandas.read_parquet`` restore ``index`` as the
    frame's index (LeRobot writes tasks.parquet from a DataFrame indexed by task)."""
    cols = [
        {"name": n, "field_name": n, "pandas_type": t, "numpy_type": t, "metadata": None}
        for n, t in columns
    ]
    cols.append(
        {
            "name": index,
            "field_name": index,
            "pandas_type": "unicode",
            "numpy_type": "object",
            "metadata": None,
        }
    )
    doc = {
        "index_columns": [index],
        "column_indexes": [
            {
                "name": None,
                "field_name": None,
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": {"encoding": "UTF-8"},
            }
        ],
        "columns": cols,
        "creator": {"library": "pyarrow", "version": "glove-teleop"},
        "pandas_version": "2.2.0",
    }
    return json.dumps(doc).encode()


def write_lerobot_dataset(
    episodes: Sequence[Episode],
    out: str | Path,
    *,
    extras: dict[str, Any] | None = None,
    camera: DatasetCamera | None = None,
    progress: Callable[[int], None] | None = None,
) -> DatasetSummary:
    """Write ``episodes`` as a LeRobot v3.0 dataset in folder ``out`` (new, or empty).

    All episodes must be of one robot (its joints) and one control period. ``extras`` go into
    ``meta/teleop.json`` beside the vocabularies. With ``camera``, each episode is rendered from
    that model camera (:func:`~teleop.dataset.camera_frames.episode_frames`) into the videos, one
    frame per row. ``progress(k)`` is called after episode ``k`` is written. A write that fails
    leaves no dataset: what it wrote is removed.

    Raises:
        DatasetError: no pyarrow, no episodes, episodes that do not fit together, ``out`` not
            empty.
        EpisodeError: with ``camera``, an episode whose replay departs from its record.
        VideoError, RenderError: with ``camera``, no ``[video]`` extra, no OpenGL context or a
            bad camera.
    """
    pa = require_pyarrow()
    import pyarrow.parquet as pq

    if camera is not None:
        from teleop.sim.video import require_encoder

        require_encoder()  # the extra, before any work

    root = Path(out)
    if not episodes:
        raise DatasetError("a dataset needs at least one episode")
    first = episodes[0]
    for k, ep in enumerate(episodes):
        if ep.robot != first.robot or ep.joint_names != first.joint_names:
            raise DatasetError(
                f"episode {k} is of robot {ep.robot!r} ({len(ep.joint_names)} joints), episode 0 "
                f"of {first.robot!r}: a dataset holds one robot"
            )
        if abs(ep.period_s - first.period_s) > 1e-12:
            raise DatasetError(
                f"episode {k} ticks every {ep.period_s} s, episode 0 every {first.period_s} s"
            )
        if len(ep) < 2:
            raise DatasetError(f"episode {k} has {len(ep)} tick(s); a dataset episode needs 2")
    fps_f = 1.0 / first.period_s
    fps = round(fps_f)
    if abs(fps - fps_f) > 1e-9 * fps_f:
        raise DatasetError(f"the control period {first.period_s} s is not a whole fps")
    if root.exists() and (not root.is_dir() or any(root.iterdir())):
        raise DatasetError(f"{root}: exists and is not an empty folder")
    existed = root.exists()
    root.mkdir(parents=True, exist_ok=True)
    try:
        return _write(pa, pq, episodes, root, fps, extras, camera, progress)
    except BaseException:
        if existed:  # it was empty: empty it again
            for p in list(root.iterdir()):
                shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
        else:
            shutil.rmtree(root, ignore_errors=True)
        raise


def _write(
    pa: Any,
    pq: Any,
    episodes: Sequence[Episode],
    root: Path,
    fps: int,
    extras: dict[str, Any] | None,
    camera: DatasetCamera | None,
    progress: Callable[[int], None] | None,
) -> DatasetSummary:
    first = episodes[0]
    features = _features(first)
    data_features = dict(features)  # the parquet columns: every feature but the videos
    if camera is not None:
        features = {
            **{k: v for k, v in features.items() if k.startswith("observation.")},
            camera.key: _video_feature(camera, fps),
            **{k: v for k, v in features.items() if not k.startswith("observation.")},
        }
    videos = _Videos(root, camera, fps) if camera is not None else None
    try:
        return _write_all(
            pa, pq, episodes, root, fps, extras, features, data_features, videos, progress
        )
    except BaseException:
        if videos is not None:
            videos.discard()  # stops ffmpeg before the folder goes
        raise


def _write_all(
    pa: Any,
    pq: Any,
    episodes: Sequence[Episode],
    root: Path,
    fps: int,
    extras: dict[str, Any] | None,
    features: dict[str, dict[str, Any]],
    data_features: dict[str, dict[str, Any]],
    videos: _Videos | None,
    progress: Callable[[int], None] | None,
) -> DatasetSummary:
    first = episodes[0]
    camera = None if videos is None else videos.camera
    tasks: list[str] = []
    vocabs = {"command": _Vocab(), "gesture": _Vocab(), "status": _Vocab()}
    # rows of one frame, uncompressed, to close a data file at DATA_FILES_SIZE_MB as LeRobot does
    frame_bytes = sum(
        4 * int(np.prod(f["shape"])) if f["dtype"] == "float32" else 8
        for f in data_features.values()
    )
    chunk, file_i = 0, 0
    file_bytes = 0
    pending: list[dict[str, NDArray]] = []
    episode_rows: list[dict[str, Any]] = []
    all_cols: list[dict[str, NDArray]] = []
    index0 = 0

    def flush() -> None:
        if not pending:
            return
        cols = {k: np.concatenate([p[k] for p in pending]) for k in data_features}
        table = pa.table({k: _arrow_column(pa, v) for k, v in cols.items()})
        path = root / DATA_PATH.format(chunk_index=chunk, file_index=file_i)
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_parquet(pq, table, path)
        pending.clear()

    for k, ep in enumerate(episodes):
        n = len(ep)
        if pending and file_bytes + n * frame_bytes > DATA_FILES_SIZE_MB * 1024**2:
            flush()
            file_bytes = 0
            file_i += 1
            if file_i == CHUNKS_SIZE:
                chunk, file_i = chunk + 1, 0
        if ep.task not in tasks:
            tasks.append(ep.task)
        cols = _columns(ep, k, index0, tasks.index(ep.task), vocabs)
        pending.append(cols)
        file_bytes += n * frame_bytes
        ep_stats = {name: _stats(v) for name, v in cols.items()}
        all_cols.append(cols)
        row: dict[str, Any] = {
            "episode_index": k,
            "tasks": [ep.task],
            "length": n,
            "data/chunk_index": chunk,
            "data/file_index": file_i,
            "dataset_from_index": index0,
            "dataset_to_index": index0 + n,
            "meta/episodes/chunk_index": 0,
            "meta/episodes/file_index": 0,
        }
        if videos is not None:
            row.update(videos.add(ep, k))
            ep_stats = _in_feature_order(features, {**ep_stats, videos.key: videos.last_stats})
        for name, st in ep_stats.items():
            for s, v in st.items():
                row[f"stats/{name}/{s}"] = v.tolist()
        episode_rows.append(row)
        index0 += n
        if progress is not None:
            progress(k)
    flush()
    video_summary = None if videos is None else videos.close()

    # meta/episodes: one row per episode (LeRobotDatasetMetadata.save_episode's columns)
    ep_table = pa.table({key: [r[key] for r in episode_rows] for key in episode_rows[0]})
    ep_path = root / EPISODES_PATH.format(chunk_index=0, file_index=0)
    ep_path.parent.mkdir(parents=True, exist_ok=True)
    _write_parquet(pq, ep_table, ep_path)

    # meta/tasks.parquet: task (the pandas index) -> task_index
    task_table = pa.table(
        {"task_index": pa.array(range(len(tasks)), type=pa.int64()), "task": pa.array(tasks)}
    )
    task_table = task_table.replace_schema_metadata(
        {"pandas": _pandas_index_metadata("task", [("task_index", "int64")])}
    )
    _write_parquet(pq, task_table, root / TASKS_PATH)

    # meta/stats.json: over every frame of every episode
    total = {name: _stats(np.concatenate([c[name] for c in all_cols])) for name in data_features}
    if videos is not None:
        total = _in_feature_order(features, {**total, videos.key: videos.total_stats})
    _write_json(root / "meta" / "stats.json", _stats_json(total))

    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": first.robot,
        "total_episodes": len(episodes),
        "total_frames": index0,
        "total_tasks": len(tasks),
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILES_SIZE_MB,
        "video_files_size_in_mb": VIDEO_FILES_SIZE_MB,
        "fps": fps,
        "splits": {"train": f"0:{len(episodes)}"},
        "data_path": DATA_PATH,
        "video_path": None if camera is None else VIDEO_PATH,
        "features": features,
    }
    _write_json(root / "meta" / "info.json", info)
    teleop_doc = {
        "teleop.command": vocabs["command"].names,
        "teleop.gesture": vocabs["gesture"].names,
        "teleop.gesture_none": -1,
        "teleop.status": vocabs["status"].names,
        "episodes": [dict(ep.meta) for ep in episodes],
        **(extras or {}),
    }
    _write_json(root / "meta" / "teleop.json", teleop_doc)
    size = sum(p.stat().st_size for p in root.rglob("*") if p.is_file())
    return DatasetSummary(root, len(episodes), index0, tasks, fps, size, video_summary)


def _in_feature_order(features: dict[str, Any], stats: dict[str, Any]) -> dict[str, Any]:
    return {k: stats[k] for k in features if k in stats}


class _Videos:
    """One camera's MP4 files: the episodes' frames one after another, a new file past
    VIDEO_FILES_SIZE_MB; what each episode's row of meta/episodes says of them."""

    def __init__(self, root: Path, camera: DatasetCamera, fps: int) -> None:
        from teleop.dataset.camera_frames import PixelStats

        self.root, self.camera, self.fps = root, camera, fps
        self.key = camera.key
        self.chunk, self.file = 0, 0
        self.total = PixelStats()
        self.last = PixelStats()
        self.files: list[Path] = []
        self.frames = 0
        self._writer: Any = None
        self._open()

    def _open(self) -> None:
        from teleop.sim.video import VideoWriter

        path = self.root / VIDEO_PATH.format(
            video_key=self.key, chunk_index=self.chunk, file_index=self.file
        )
        path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = VideoWriter(
            path,
            width=self.camera.width,
            height=self.camera.height,
            fps=self.fps,
            keyframe_interval=VIDEO_KEYFRAME_INTERVAL,
        )
        self.files.append(path)

    def add(self, ep: Episode, k: int) -> dict[str, Any]:
        """Render and encode episode ``k``; its ``videos/<key>/...`` columns."""
        from teleop.dataset.camera_frames import PixelStats, episode_frames

        w = self._writer
        if w.frames and os.path.getsize(w.partial) > VIDEO_FILES_SIZE_MB * 1024**2:
            w.close()
            self.file += 1
            if self.file == CHUNKS_SIZE:
                self.chunk, self.file = self.chunk + 1, 0
            self._open()
            w = self._writer
        start = w.frames
        self.last = PixelStats()
        for frame in episode_frames(ep, self.camera):
            w.append(frame)
            self.last.add(frame)
        n = w.frames - start
        if n != len(ep):  # pragma: no cover - episode_frames yields one frame per row
            raise DatasetError(f"episode {k}: {n} camera frames for {len(ep)} rows")
        self.total.merge(self.last)
        self.frames += n
        p = f"videos/{self.key}"
        return {
            f"{p}/chunk_index": self.chunk,
            f"{p}/file_index": self.file,
            f"{p}/from_timestamp": start / self.fps,
            f"{p}/to_timestamp": (start + n) / self.fps,
        }

    @property
    def last_stats(self) -> dict[str, NDArray]:
        return self.last.stats(QUANTILES)

    @property
    def total_stats(self) -> dict[str, NDArray]:
        return self.total.stats(QUANTILES)

    def close(self) -> dict[str, dict[str, Any]]:
        """Finish the last file; the summary of the videos."""
        self._writer.close()
        return {
            self.key: {
                "files": len(self.files),
                "frames": self.frames,
                "bytes": sum(p.stat().st_size for p in self.files),
                "width": self.camera.width,
                "height": self.camera.height,
                "camera": self.camera.name,
            }
        }

    def discard(self) -> None:
        if self._writer is not None:
            self._writer.close(discard=True)


def _write_json(path: Path, doc: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w", encoding="utf-8") as fh:
        fh.write(json.dumps(doc, indent=4, ensure_ascii=False) + "\n")


def _write_parquet(pq: Any, table: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as fh:
        pq.write_table(table, fh, compression="snappy")


def read_frames(root: str | Path, episode_index: int | None = None) -> dict[str, NDArray]:
    """The frames of a LeRobot dataset (every data file), or of one episode, as numpy arrays by
    column (list columns as (n, k) arrays), in ``index`` order.

    Raises:
        DatasetError: no pyarrow, or not a dataset (no info.json, no data files).
    """
    require_pyarrow()
    import pyarrow.parquet as pq

    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not info_path.exists():
        raise DatasetError(f"{root}: not a LeRobot dataset (no meta/info.json)")
    raw = read_regular_file(info_path, f"{root}: meta/info.json", DatasetError, max_bytes=2**24)
    # deep nesting, huge integers, NaN, non-UTF-8 text: one DatasetError naming the dataset
    info = loads_json(raw, str(root), DatasetError, refusal="not a LeRobot dataset")
    if not isinstance(info, dict) or not isinstance(info.get("features"), dict):
        raise DatasetError(f"{root}: not a LeRobot dataset (meta/info.json has no features object)")
    paths = sorted((root / "data").glob("*/*.parquet"))
    if not paths:
        raise DatasetError(f"{root}: no data files under data/")
    out: dict[str, list[NDArray]] = {}
    for path in paths:
        table = pq.read_table(path)
        for name in table.column_names:
            col = table.column(name).combine_chunks()
            shape = info["features"].get(name, {}).get("shape", [1])
            if list(shape) == [1]:
                arr = col.to_numpy(zero_copy_only=False)
            else:
                arr = col.flatten().to_numpy(zero_copy_only=False).reshape(len(col), -1)
            out.setdefault(name, []).append(arr)
    frames = {k: np.concatenate(v) for k, v in out.items()}
    order = np.argsort(frames["index"], kind="stable")
    frames = {k: v[order] for k, v in frames.items()}
    if episode_index is not None:
        keep = frames["episode_index"] == episode_index
        if not np.any(keep):
            raise DatasetError(f"{root}: no episode {episode_index}")
        frames = {k: v[keep] for k, v in frames.items()}
    return frames
