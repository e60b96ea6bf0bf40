"""Episodes as a LeRobot dataset, format v3.0 (``codebase_version`` ``"v3.0"``).

The layout, as LeRobot (huggingface/lerobot, ``src/lerobot/datasets``: ``utils.py``,
``dataset_metadata.py``, ``compute_stats.py``; docs ``lerobot-dataset-v3``) writes it::

    OUT/meta/info.json                              schema, fps, counts, path templates
    OUT/meta/stats.json                             per feature: min max mean std count q01..q99
    OUT/meta/tasks.parquet                          task (the index) -> task_index
    OUT/meta/episodes/chunk-000/file-000.parquet    one row per episode: length, tasks, offsets
    OUT/data/chunk-000/file-000.parquet             one row per frame, many episodes per file
    OUT/meta/teleop.json                            this project's extras (vocabularies, sources)

One frame per control tick (100 Hz, ``fps`` 100): the tick is where an action is applied, and
the glove's 66.7 Hz is not a whole number of frames per second, which ``fps`` must be. Frame ``k``
of an episode holds the robot at the start of tick ``k + 1`` (``observation.*``) and what that
tick did (``action``: the joint targets sent to the position servos, then the suction), so the
actions replayed through a fresh cell give the recorded TCP path. No camera frames (``video_path``
is null). Needs pyarrow (the ``[dataset]`` extra); docs/datasets.md has the columns.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from glove.atomic import atomic_write
from glove.validation import loads_json, read_regular_file
from teleop.dataset.episode import Episode, EpisodeError

if TYPE_CHECKING:  # pragma: no cover
    pass

__all__ = [
    "CHUNKS_SIZE",
    "CODEBASE_VERSION",
    "DATA_FILES_SIZE_MB",
    "DATA_PATH",
    "EPISODES_PATH",
    "QUANTILES",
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
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
TASKS_PATH = "meta/tasks.parquet"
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

    def to_dict(self) -> dict[str, Any]:
        return {
            "dataset": str(self.root),
            "episodes": self.episodes,
            "frames": self.frames,
            "tasks": list(self.tasks),
            "fps": self.fps,
            "bytes": self.bytes,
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
) -> DatasetSummary:
    """Write ``episodes`` as a LeRobot v3.0 dataset in folder ``out`` (new, or empty).

    All episodes must be of one robot (its joints) and one control period. ``extras`` go into
    ``meta/teleop.json`` beside the vocabularies.

    Raises:
        DatasetError: no pyarrow, no episodes, episodes that do not fit together, ``out`` not
            empty.
    """
    pa = require_pyarrow()
    import pyarrow.parquet as pq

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
    root.mkdir(parents=True, exist_ok=True)

    features = _features(first)
    tasks: list[str] = []
    vocabs = {"command": _Vocab(), "gesture": _Vocab(), "status": _Vocab()}
    # rows of one frame, uncompressed, to close a data file at DATA_FILES_SIZE_MB as LeRobot does
    frame_bytes = sum(
        4 * int(np.prod(f["shape"])) if f["dtype"] == "float32" else 8 for f in features.values()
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
        cols = {k: np.concatenate([p[k] for p in pending]) for k in features}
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
        for name, st in ep_stats.items():
            for s, v in st.items():
                row[f"stats/{name}/{s}"] = v.tolist()
        episode_rows.append(row)
        index0 += n
    flush()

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
    total = {name: _stats(np.concatenate([c[name] for c in all_cols])) for name in features}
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
        "video_path": None,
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
    return DatasetSummary(root, len(episodes), index0, tasks, fps, size)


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
