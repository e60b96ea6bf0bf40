"""The LeRobot v3.0 layout, written down independently of the writer: what
``LeRobotDatasetMetadata`` (huggingface/lerobot ``src/lerobot/datasets/dataset_metadata.py``,
``utils.py``, ``compute_stats.py``) writes and reads. :func:`check_lerobot_v3` asserts every
required key and dtype of a dataset folder, with pyarrow."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

INFO_KEYS = {
    "codebase_version": str,
    "robot_type": str,
    "total_episodes": int,
    "total_frames": int,
    "total_tasks": int,
    "chunks_size": int,
    "data_files_size_in_mb": int,
    "video_files_size_in_mb": int,
    "fps": int,
    "splits": dict,
    "data_path": str,
    "features": dict,
}
DEFAULT_FEATURES = {
    "timestamp": "float32",
    "frame_index": "int64",
    "episode_index": "int64",
    "index": "int64",
    "task_index": "int64",
}
EPISODE_COLUMNS = {
    "episode_index": "int64",
    "tasks": "list<string>",
    "length": "int64",
    "data/chunk_index": "int64",
    "data/file_index": "int64",
    "dataset_from_index": "int64",
    "dataset_to_index": "int64",
    "meta/episodes/chunk_index": "int64",
    "meta/episodes/file_index": "int64",
}
STATS = ("min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99")
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
"""LeRobot's DEFAULT_VIDEO_PATH (``utils.py``)."""
VIDEO_INFO_KEYS = {
    "video.height": int,
    "video.width": int,
    "video.codec": str,
    "video.pix_fmt": str,
    "video.fps": int,
    "video.channels": int,
    "video.is_depth_map": bool,
    "has_audio": bool,
}
"""What ``get_video_info`` (``video_utils.py``) puts into a video feature's ``info``."""
VIDEO_EPISODE_COLUMNS = {
    "chunk_index": "int64",
    "file_index": "int64",
    "from_timestamp": "double",
    "to_timestamp": "double",
}
"""``videos/<key>/...`` of meta/episodes (``dataset_metadata.py``, ``_save_episode_video``)."""


def _arrow_type(pa, ft: dict):
    base = {
        "float32": pa.float32(),
        "float64": pa.float64(),
        "int64": pa.int64(),
        "bool": pa.bool_(),
    }[ft["dtype"]]
    shape = tuple(ft["shape"])
    return base if shape == (1,) else pa.list_(base, shape[0])


def check_lerobot_v3(root: Path) -> dict:
    """Assert that ``root`` is a LeRobot v3.0 dataset (with or without videos); its info.json."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    info = json.loads((root / "meta" / "info.json").read_text())
    for key, typ in INFO_KEYS.items():
        assert key in info, f"info.json lacks {key}"
        assert isinstance(info[key], typ), f"info.json {key}: {type(info[key]).__name__}"
    assert info["codebase_version"] == "v3.0"
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    videos = {k: ft for k, ft in info["features"].items() if ft["dtype"] == "video"}
    assert "video_path" in info
    assert info["video_path"] == (VIDEO_PATH if videos else None)
    for key, ft in videos.items():
        assert key.startswith("observation.images."), key
        assert ft["names"] == ["height", "width", "channels"], key
        h, w, c = ft["shape"]
        assert c == 3
        for k, typ in VIDEO_INFO_KEYS.items():
            assert isinstance(ft["info"][k], typ), (key, k)
        assert (ft["info"]["video.height"], ft["info"]["video.width"]) == (h, w)
        assert ft["info"]["video.fps"] == info["fps"], "one frame per row"
        assert ft["info"]["video.channels"] == 3
    assert info["splits"] == {"train": f"0:{info['total_episodes']}"}
    features = info["features"]
    for name, dtype in DEFAULT_FEATURES.items():
        assert features[name] == {"dtype": dtype, "shape": [1], "names": None}, name
    for name in ("observation.state", "action"):
        ft = features[name]
        assert ft["dtype"] == "float32" and len(ft["shape"]) == 1
        assert isinstance(ft["names"], list) and len(ft["names"]) == ft["shape"][0]
    for name, ft in features.items():
        assert "/" not in name, name  # LeRobot refuses such names
        assert set(ft) >= {"dtype", "shape", "names"}, name

    # data: one row per frame, every feature a column of its dtype and shape
    paths = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    assert paths, "no data files"
    tables = [pq.read_table(p) for p in paths]
    columns = {k: ft for k, ft in features.items() if ft["dtype"] != "video"}  # no video column
    for t in tables:
        assert set(t.column_names) == set(columns), set(t.column_names) ^ set(columns)
        for name, ft in columns.items():
            assert t.schema.field(name).type == _arrow_type(pa, ft), (
                name,
                t.schema.field(name).type,
            )
    data = pa.concat_tables(tables)
    n = data.num_rows
    assert n == info["total_frames"]
    index = data.column("index").to_numpy()
    assert index.tolist() == list(range(n)), "index is not 0..total_frames-1"

    # meta/episodes: one row per episode, offsets that tile the frames
    eps = pq.read_table(root / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
    assert eps.num_rows == info["total_episodes"]
    for col, typ in EPISODE_COLUMNS.items():
        got = eps.schema.field(col).type
        if typ == "list<string>":  # the list's field name ("item", "element") does not matter
            assert pa.types.is_list(got) and got.value_type == pa.string(), (col, got)
        else:
            assert str(got) == typ, (col, got)
    for key in videos:
        for col, typ in VIDEO_EPISODE_COLUMNS.items():
            got = eps.schema.field(f"videos/{key}/{col}").type
            assert str(got) == typ, (key, col, got)
    rows = eps.to_pylist()
    ep_idx = data.column("episode_index").to_numpy()
    frame_idx = data.column("frame_index").to_numpy()
    ts = data.column("timestamp").to_numpy()
    start = 0
    for k, row in enumerate(rows):
        assert row["episode_index"] == k
        assert row["dataset_from_index"] == start
        assert row["dataset_to_index"] == start + row["length"]
        sl = slice(row["dataset_from_index"], row["dataset_to_index"])
        assert np.all(ep_idx[sl] == k)
        assert frame_idx[sl].tolist() == list(range(row["length"]))
        np.testing.assert_allclose(ts[sl], frame_idx[sl] / info["fps"], atol=1e-4)
        for name in features:
            for s in STATS:
                assert f"stats/{name}/{s}" in row, f"episode {k} lacks stats/{name}/{s}"
        for key in videos:  # the episode's span of its video file, one frame per row
            v = {c: row[f"videos/{key}/{c}"] for c in VIDEO_EPISODE_COLUMNS}
            path = root / VIDEO_PATH.format(
                video_key=key, chunk_index=v["chunk_index"], file_index=v["file_index"]
            )
            assert path.is_file(), path
            span = v["to_timestamp"] - v["from_timestamp"]
            assert abs(span - row["length"] / info["fps"]) < 1e-9, (key, k, span)
        start += row["length"]
    assert start == n

    # meta/tasks.parquet: the task (pandas index) -> task_index
    tasks = pq.read_table(root / "meta" / "tasks.parquet")
    assert tasks.schema.field("task_index").type == pa.int64()
    assert tasks.schema.field("task").type == pa.string()
    pandas_meta = json.loads(tasks.schema.metadata[b"pandas"])
    assert pandas_meta["index_columns"] == ["task"]
    assert tasks.num_rows == info["total_tasks"]
    assert set(data.column("task_index").to_numpy()) <= set(tasks.column("task_index").to_pylist())
    for row in rows:
        assert set(row["tasks"]) <= set(tasks.column("task").to_pylist())

    # meta/stats.json: every feature, every statistic, of the feature's shape
    stats = json.loads((root / "meta" / "stats.json").read_text())
    for name, ft in features.items():
        for s in STATS:
            v = np.asarray(stats[name][s])
            # an image's statistics are per channel, scaled to [0, 1] (compute_stats.py)
            want = (1,) if s == "count" else (3, 1, 1) if name in videos else tuple(ft["shape"])
            assert v.shape == want, (name, s, v.shape)
        assert stats[name]["count"] == [n]
        if name in videos:
            assert 0 <= np.min(stats[name]["min"]) <= np.max(stats[name]["max"]) <= 1
            continue
        col = data.column(name).combine_chunks()
        values = (col if ft["shape"] == [1] else col.flatten()).to_numpy().reshape(n, -1)
        np.testing.assert_allclose(stats[name]["min"], values.min(axis=0), rtol=1e-6)
        np.testing.assert_allclose(stats[name]["max"], values.max(axis=0), rtol=1e-6)
    return info
