"""The Rerun recorder: every stage's output into one ``.rrd`` file; :func:`read_rrd` reads it back.

Nothing is shown or sent over a network: a :class:`Recorder` writes a file (or, with ``path=None``,
nothing at all, so a session can always call it). Time lines: ``sim_time`` (a duration, seconds of
the sample clock) on everything, ``sample`` (the glove sample index) on the glove streams.

Entities (``world`` is z up, right-handed, metres), and the method that logs them:

=========================  ====================================================  ===============
entity                     what                                                  method
=========================  ====================================================  ===============
``world/<body>``           body pose in the world per tick (``Transform3D``);    ``log_bodies``
                           static for bodies welded to the world
``world/<body>/<geom>``    the geom's shape, placed by a static ``Transform3D``  ``log_model``
``world/tcp``              TCP pose (``Transform3D`` and axes)                   ``log_tcp``
``plots/tcp_pos_m``        TCP x, y, z [m] as scalars                            ``log_tcp``
``glove/angles_deg``       22 joint angles [deg]                                 ``log_glove``
``glove/button``           button, 0/1                                           ``log_glove``
``spotting/net1``, 2       net outputs (net 2 only on samples where it ran)      ``log_spot``
``spotting/fresh``         1 on the first sample of a newly spotted gesture      ``log_spot``
``spotting/gesture``       ``TextLog``: the reported gesture, "" for None        ``log_spot``
``spotting/candidate``     ``TextLog``: net 1's candidate, "" for None           ``log_spot``
``teleop/command``         ``TextLog``: the command label                        ``log_command``
``teleop/status``          ``TextLog``: the controller status (non-OK: WARN)     ``log_status``
``<path>``                 any scalars                                           ``log_scalars``
=========================  ====================================================  ===============

Per-tick data is buffered per entity and sent with ``send_columns`` every ``flush_rows`` rows and
on :meth:`Recorder.flush`/:meth:`Recorder.close` (``rr.log`` costs ~100 µs a call; a column costs
microseconds per row). The file is written under a temporary name and renamed on
:meth:`Recorder.close`, so a crash never leaves a half ``.rrd`` under the final name; leaving a
``with`` block by an exception discards the file. Quaternions go through :mod:`teleop.frames`
(MuJoCo wxyz → Rerun xyzw).
"""

from __future__ import annotations

import logging
import math
import os
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr

from glove.layout import CHANNEL_NAMES
from teleop.errors import TeleopError
from teleop.frames import wxyz_to_xyzw

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

__all__ = ["Recorder", "RecorderError", "read_rrd"]

log = logging.getLogger(__name__)

SIM_TIME = "sim_time"
SAMPLE = "sample"

_PLANE_HALF_EXTENT_M = 5.0  # an infinite MuJoCo plane (size 0) is drawn as a 10 m square
_PLANE_THICKNESS_M = 0.001  # a plane is drawn as a thin box whose top face is the plane
_TCP_AXIS_LENGTH_M = 0.08


class RecorderError(TeleopError):
    """A recording cannot be written or read, or a stream changed shape mid-recording."""


class _Stream:
    """The buffered rows of one entity: times, optional sample indices, values."""

    __slots__ = ("entity", "kind", "width", "with_sample", "t", "seq", "values", "levels")

    def __init__(self, entity: str, kind: str, width: int | None, with_sample: bool) -> None:
        self.entity = entity
        self.kind = kind  # "scalars" | "text" | "transform"
        self.width = width
        self.with_sample = with_sample
        self.t: list[float] = []
        self.seq: list[int] = []
        self.values: list[Any] = []
        self.levels: list[str] = []


class Recorder:
    """Writes a Rerun ``.rrd`` recording of a session.

    Args:
        path: the ``.rrd`` file to write, or ``None`` for a recorder that records nothing.
        app_id: Rerun application id.
        recording_id: Rerun recording id (random when ``None``); give one to make runs comparable.
        flush_rows: rows buffered per entity before they are sent.

    Raises:
        RecorderError: the folder of ``path`` does not exist, or ``flush_rows`` < 1.
    """

    def __init__(
        self,
        path: str | os.PathLike | None,
        *,
        app_id: str = "glove-teleop",
        recording_id: str | None = None,
        flush_rows: int = 4096,
    ) -> None:
        if isinstance(flush_rows, bool) or not isinstance(flush_rows, int) or flush_rows < 1:
            raise RecorderError(f"Recorder: flush_rows must be an integer ≥ 1, got {flush_rows!r}")
        self._flush_rows = flush_rows
        self._streams: dict[str, _Stream] = {}
        self._bodies: dict[str, Any] | None = None
        self._body_t: list[float] = []
        self._body_pos: list[np.ndarray] = []
        self._body_quat: list[np.ndarray] = []
        self._static_done: set[str] = set()
        self.path = None if path is None else Path(path)
        self._tmp: Path | None = None
        self._rec: rr.RecordingStream | None = None
        if self.path is None:
            return
        if not self.path.parent.is_dir():
            raise RecorderError(f"recording {self.path}: folder {self.path.parent} does not exist")
        if self.path.is_dir():
            raise RecorderError(f"recording {self.path}: is a folder, expected a file name")
        self._tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.{id(self):x}.tmp")
        self._rec = rr.RecordingStream(app_id, recording_id=recording_id)
        self._rec.save(self._tmp)
        # a recorder dropped without close() must not leave its temporary file behind
        self._finalizer = weakref.finalize(self, _discard_unclosed, self._rec, self._tmp, self.path)
        self._rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # -- life cycle -------------------------------------------------------------------------------

    @property
    def enabled(self) -> bool:
        """False for ``path=None`` and after :meth:`close`."""
        return self._rec is not None

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(discard=exc_type is not None)

    def flush(self) -> None:
        """Send every buffered row to the file."""
        if self._rec is None:
            return
        for stream in self._streams.values():
            self._send(stream)
        self._send_bodies()
        self._rec.flush()

    def close(self, *, discard: bool = False) -> None:
        """Flush, finish the file and move it to its final name (or delete it when ``discard``)."""
        rec = self._rec
        if rec is None:
            return
        self._finalizer.detach()
        flushed = False
        try:
            if not discard:
                self.flush()
                flushed = True
        finally:
            self._rec = None
            published = False
            try:
                rec.flush()
                rec.disconnect()  # closes the file sink
                if flushed:
                    os.replace(self._tmp, self.path)
                    published = True
            finally:
                if not published:
                    self._tmp.unlink(missing_ok=True)
                    log.warning("recording %s not written (discarded after an error)", self.path)

    # -- buffering --------------------------------------------------------------------------------

    def _stream(self, entity: str, kind: str, width: int | None, with_sample: bool) -> _Stream:
        s = self._streams.get(entity)
        if s is None:
            s = self._streams[entity] = _Stream(entity, kind, width, with_sample)
        elif s.kind != kind or s.width != width or s.with_sample != with_sample:
            have = f"{s.kind}" + (f" of {s.width} value(s)" if s.width is not None else "")
            got = f"{kind}" + (f" of {width} value(s)" if width is not None else "")
            raise RecorderError(f"entity {entity!r}: logged as {have} before, now as {got}")
        return s

    def _row(
        self, s: _Stream, t: float, value: Any, *, seq: int | None = None, level: str | None = None
    ) -> None:
        s.t.append(_time(t, s.entity))
        if s.with_sample:
            s.seq.append(seq)
        s.values.append(value)
        if level is not None:
            s.levels.append(level)
        if len(s.t) >= self._flush_rows:
            self._send(s)

    def _indexes(self, t: Sequence[float], seq: Sequence[int] | None) -> list:
        idx = [rr.TimeColumn(SIM_TIME, duration=np.asarray(t, dtype=np.float64))]
        if seq is not None:
            idx.append(rr.TimeColumn(SAMPLE, sequence=np.asarray(seq, dtype=np.int64)))
        return idx

    def _send(self, s: _Stream) -> None:
        if not s.t or self._rec is None:
            return
        idx = self._indexes(s.t, s.seq if s.with_sample else None)
        if s.kind == "scalars":
            cols = rr.Scalars.columns(
                scalars=np.asarray(s.values, dtype=np.float64).reshape(len(s.t), -1)
            )
        elif s.kind == "text":
            cols = rr.TextLog.columns(text=s.values, level=s.levels or None)
        else:  # transform
            pos = np.asarray([v[0] for v in s.values], dtype=np.float64)
            quat = np.asarray([v[1] for v in s.values], dtype=np.float64)
            cols = rr.Transform3D.columns(translation=pos, quaternion=quat)
        self._rec.send_columns(s.entity, indexes=idx, columns=cols)
        s.t.clear()
        s.seq.clear()
        s.values.clear()
        s.levels.clear()

    def _send_bodies(self) -> None:
        if not self._body_t or self._rec is None or self._bodies is None:
            return
        idx = self._indexes(self._body_t, None)
        pos = np.stack(self._body_pos)  # (T, B, 3)
        quat = wxyz_to_xyzw(np.stack(self._body_quat))  # (T, B, 4)
        for k, entity in enumerate(self._bodies["moving_paths"]):
            self._rec.send_columns(
                entity,
                indexes=idx,
                columns=rr.Transform3D.columns(translation=pos[:, k], quaternion=quat[:, k]),
            )
        self._body_t.clear()
        self._body_pos.clear()
        self._body_quat.clear()

    def _static(self, entity: str, *archetypes: Any) -> None:
        if self._rec is None:
            return
        for a in archetypes:
            self._rec.log(entity, a, static=True)

    def _series_names(self, entity: str, names: Sequence[str] | None, width: int) -> None:
        if names is None or entity in self._static_done:
            return
        names = [str(n) for n in names]
        if len(names) != width:
            raise RecorderError(
                f"entity {entity!r}: {len(names)} series name(s) for {width} value(s)"
            )
        self._static(entity, rr.SeriesLines(names=names))
        self._static_done.add(entity)

    # -- the 3D cell ------------------------------------------------------------------------------

    def log_model(self, model: mujoco.MjModel) -> None:
        """Log the cell's geometry once, as static shapes under ``world/<body>/<geom>``.

        Boxes, spheres, capsules, cylinders and ellipsoids are drawn as such, a plane as a large
        thin box; meshes, height fields and SDFs are skipped (logged at INFO). Invisible geoms
        (alpha 0) are skipped. Bodies welded to the world get their (fixed) pose here as a static
        transform.
        """
        if self._rec is None:
            return
        import mujoco

        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        self._setup_bodies(model, data)
        paths = self._bodies["paths"]
        for g in range(model.ngeom):
            rgba = (
                model.mat_rgba[model.geom_matid[g]]
                if model.geom_matid[g] >= 0
                else model.geom_rgba[g]
            )
            if rgba[3] <= 0:
                continue
            shape = _geom_shape(model, g, rgba)
            if shape is None:
                log.info(
                    "geom %s: type %d is not drawn (only primitive shapes are)",
                    _name(model, "geom", g),
                    int(model.geom_type[g]),
                )
                continue
            geom = rr.escape_entity_path_part(_name(model, "geom", g))
            entity = f"{paths[model.geom_bodyid[g]]}/{geom}"
            pose = rr.Transform3D(
                translation=model.geom_pos[g], quaternion=wxyz_to_xyzw(model.geom_quat[g])
            )
            self._static(entity, pose, shape)

    def _setup_bodies(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self._bodies is not None:
            if self._bodies["nbody"] != model.nbody:
                raise RecorderError(
                    f"log_bodies: the model has {model.nbody} bodies, the recording was set up "
                    f"with {self._bodies['nbody']}"
                )
            return
        paths = [
            "world/" + rr.escape_entity_path_part(_name(model, "body", b))
            for b in range(model.nbody)
        ]
        moving = [
            b
            for b in range(1, model.nbody)
            if model.body_weldid[b] != 0 or model.body_mocapid[b] >= 0
        ]
        for b in range(1, model.nbody):
            if b not in moving:
                self._static(
                    paths[b],
                    rr.Transform3D(
                        translation=data.xpos[b], quaternion=wxyz_to_xyzw(data.xquat[b])
                    ),
                )
        self._bodies = {
            "nbody": model.nbody,
            "paths": paths,
            "moving": np.asarray(moving, dtype=np.intp),
            "moving_paths": [paths[b] for b in moving],
        }

    def log_bodies(self, t: float, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Log the world pose (``data.xpos``/``xquat``) of each body that can move, at ``t`` [s]."""
        if self._rec is None:
            return
        if self._bodies is None:
            self._setup_bodies(model, data)
        elif self._bodies["nbody"] != model.nbody:
            self._setup_bodies(model, data)  # raises
        idx = self._bodies["moving"]
        self._body_t.append(_time(t, "world bodies"))
        self._body_pos.append(data.xpos[idx])  # fancy indexing copies
        self._body_quat.append(data.xquat[idx])
        if len(self._body_t) >= self._flush_rows:
            self._send_bodies()

    def log_tcp(self, t: float, pos_m: Sequence[float], quat_wxyz: Sequence[float]) -> None:
        """Log the TCP pose: position [m] and orientation (MuJoCo order w, x, y, z) in the world."""
        if self._rec is None:
            return
        pos = _vector(pos_m, 3, "log_tcp: pos_m")
        quat = _vector(quat_wxyz, 4, "log_tcp: quat_wxyz")
        if "world/tcp" not in self._static_done:
            self._static("world/tcp", rr.TransformAxes3D(_TCP_AXIS_LENGTH_M))
            self._static("plots/tcp_pos_m", rr.SeriesLines(names=["x", "y", "z"]))
            self._static_done.add("world/tcp")
        self._row(self._stream("world/tcp", "transform", None, False), t, (pos, wxyz_to_xyzw(quat)))
        self._row(self._stream("plots/tcp_pos_m", "scalars", 3, False), t, pos)

    # -- glove, spotter, commands ------------------------------------------------------------------

    def log_glove(self, t: float, i: int, angles_deg: Sequence[float], button: bool) -> None:
        """Log one glove sample: index ``i``, the 22 angles [deg] and the button."""
        if self._rec is None:
            return
        angles = _vector(angles_deg, len(CHANNEL_NAMES), f"log_glove sample {i}: angles_deg")
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise RecorderError(f"log_glove: sample index must be an integer, got {i!r}")
        self._series_names("glove/angles_deg", CHANNEL_NAMES, len(CHANNEL_NAMES))
        self._series_names("glove/button", ["button"], 1)
        self._row(
            self._stream("glove/angles_deg", "scalars", len(CHANNEL_NAMES), True),
            t,
            angles,
            seq=int(i),
        )
        self._row(
            self._stream("glove/button", "scalars", 1, True),
            t,
            (1.0 if button else 0.0,),
            seq=int(i),
        )

    def log_spot(
        self,
        t: float,
        spot: Any,
        *,
        net1_names: Sequence[str] | None = None,
        net2_names: Sequence[str] | None = None,
    ) -> None:
        """Log one spotter decision (duck-typed :class:`spotting.spot.Spot`).

        Uses ``spot.net1``, ``spot.net2`` (may be ``None``: not consulted), ``spot.fresh``,
        ``spot.gesture`` and ``spot.candidate``; the optional class names label the net plots.
        """
        if self._rec is None:
            return
        net1 = np.asarray(spot.net1, dtype=np.float64).ravel()
        self._series_names("spotting/net1", net1_names, net1.size)
        self._row(self._stream("spotting/net1", "scalars", net1.size, False), t, net1)
        if spot.net2 is not None:
            net2 = np.asarray(spot.net2, dtype=np.float64).ravel()
            self._series_names("spotting/net2", net2_names, net2.size)
            self._row(self._stream("spotting/net2", "scalars", net2.size, False), t, net2)
        self._row(
            self._stream("spotting/fresh", "scalars", 1, False), t, (1.0 if spot.fresh else 0.0,)
        )
        self._row(
            self._stream("spotting/gesture", "text", None, False),
            t,
            _text(spot.gesture),
            level="INFO",
        )
        self._row(
            self._stream("spotting/candidate", "text", None, False),
            t,
            _text(spot.candidate),
            level="DEBUG",
        )

    def log_command(self, t: float, command: Any) -> None:
        """Log a :class:`teleop.commands.command.Command` (its label) at ``t`` [s]."""
        if self._rec is None:
            return
        label = getattr(command, "label", None)
        if not isinstance(label, str):
            raise RecorderError(f"log_command: expected a Command, got {command!r}")
        self._row(self._stream("teleop/command", "text", None, False), t, label, level="INFO")

    def log_status(self, t: float, status: Any) -> None:
        """Log the controller status (an Enum's name, or a string); anything but OK is a warning."""
        if self._rec is None:
            return
        text = status.name if hasattr(status, "name") and hasattr(status, "value") else str(status)
        self._row(
            self._stream("teleop/status", "text", None, False),
            t,
            text,
            level="INFO" if text == "OK" else "WARN",
        )

    def log_scalars(
        self,
        t: float,
        path: str,
        values: Sequence[float] | float,
        names: Sequence[str] | None = None,
    ) -> None:
        """Log scalars on entity ``path`` (same length on every call); ``names`` label them."""
        if self._rec is None:
            return
        if not isinstance(path, str) or not path.strip("/"):
            raise RecorderError(f"log_scalars: expected an entity path, got {path!r}")
        v = np.atleast_1d(np.asarray(values, dtype=np.float64))
        if v.ndim != 1:
            raise RecorderError(
                f"log_scalars {path!r}: expected a flat vector, got shape {v.shape}"
            )
        self._series_names(path, names, v.size)
        self._row(self._stream(path, "scalars", v.size, False), t, v)


# -- helpers -------------------------------------------------------------------------------------


def _discard_unclosed(rec: rr.RecordingStream, tmp: Path, path: Path) -> None:
    try:
        rec.disconnect()
    except Exception:  # pragma: no cover - at interpreter exit Rerun may already be gone
        pass
    tmp.unlink(missing_ok=True)
    log.warning("recording %s was never closed: discarded", path)


def _time(t: float, where: str) -> float:
    try:
        x = float(t)
    except (TypeError, ValueError):
        raise RecorderError(f"{where}: time must be a number of seconds, got {t!r}") from None
    if not math.isfinite(x):
        raise RecorderError(f"{where}: time must be finite, got {t!r}")
    return x


def _vector(v: Any, n: int, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (n,):
        raise RecorderError(f"{what}: expected {n} values, got shape {a.shape}")
    return a.copy()


def _text(x: Any) -> str:
    return "" if x is None else str(x)


def _name(model: Any, kind: str, i: int) -> str:
    name = getattr(model, kind)(i).name
    return name if name else f"{kind}{i}"


def _geom_shape(model: Any, g: int, rgba: np.ndarray) -> Any | None:
    import mujoco

    gt = mujoco.mjtGeom
    typ = int(model.geom_type[g])
    size = model.geom_size[g]
    color = [np.clip(np.round(np.asarray(rgba) * 255), 0, 255).astype(np.uint8)]
    solid = rr.components.FillMode.Solid
    if typ == gt.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_PLANE:
        hx = size[0] if size[0] > 0 else _PLANE_HALF_EXTENT_M
        hy = size[1] if size[1] > 0 else _PLANE_HALF_EXTENT_M
        return rr.Boxes3D(
            half_sizes=[[hx, hy, _PLANE_THICKNESS_M / 2]],
            centers=[[0.0, 0.0, -_PLANE_THICKNESS_M / 2]],
            colors=color,
            fill_mode=solid,
        )
    if typ == gt.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_CAPSULE:
        # Rerun's capsule runs from z = 0 to z = length; MuJoCo's is centred: shift by half
        return rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            translations=[[0.0, 0.0, -size[1]]],
            colors=color,
            fill_mode=solid,
        )
    if typ == gt.mjGEOM_CYLINDER:
        return rr.Cylinders3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            centers=[[0.0, 0.0, 0.0]],
            colors=color,
            fill_mode=solid,
        )
    return None


# -- reading back --------------------------------------------------------------------------------


def read_rrd(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """Decode a recording into ``{entity_path: {column: values}}``, for tests and tools.

    Entity paths are as logged (no leading ``/``); Rerun's own ``__properties`` are left out. For
    each entity, temporal rows from all its chunks are concatenated in logging order:

    - ``"sim_time"`` → float seconds, ``"sample"`` → int64 (``np.ndarray`` of shape ``(rows,)``);
    - a numeric component, e.g. ``"Scalars:scalars"`` or ``"Transform3D:translation"`` →
      ``np.ndarray`` of shape ``(rows, instances, *element)`` (a list of arrays when the row
      lengths differ);
    - any other component (``"TextLog:text"``) → a list (rows) of lists (instances).

    Static components are under ``"static:" + name`` with one row's value (the last logged).

    Raises:
        RecorderError: the file is missing or is not a Rerun recording.
    """
    from rerun.chunk import RrdReader

    path = Path(path)
    if not path.is_file():
        raise RecorderError(f"recording {path}: no such file")
    try:
        chunks = list(RrdReader(path).stream())
    except Exception as exc:  # the reader raises plain ValueError/OSError with its own wording
        raise RecorderError(
            f"recording {path}: cannot read it as a Rerun .rrd file ({exc})"
        ) from None
    temporal: dict[str, list] = {}
    static: dict[str, dict[str, Any]] = {}
    for ch in chunks:
        entity = ch.entity_path.lstrip("/")
        if entity.startswith("__"):
            continue
        batch = ch.to_record_batch()
        if ch.is_static:
            out = static.setdefault(entity, {})
            for name in batch.schema.names:
                if name.startswith("rerun.controls"):
                    continue
                rows = batch.column(name).to_pylist()
                out[f"static:{name}"] = _decode_rows(rows[-1:])[0] if rows else None
            continue
        temporal.setdefault(entity, []).append(batch)
    result: dict[str, dict[str, Any]] = {}
    for entity in sorted(set(temporal) | set(static)):
        cols: dict[str, Any] = {}
        batches = temporal.get(entity, [])
        if batches:
            row_ids: list[bytes] = []
            gathered: dict[str, list] = {}
            n = 0
            for b in batches:
                rows = b.num_rows
                row_ids.extend(b.column("rerun.controls.RowId").to_pylist())
                for name in b.schema.names:
                    if name.startswith("rerun.controls"):
                        continue
                    gathered.setdefault(name, [None] * n).extend(_column_values(b.column(name)))
                n += rows
                for vals in gathered.values():
                    vals.extend([None] * (n - len(vals)))
            order = sorted(
                range(n), key=row_ids.__getitem__
            )  # RowIds are time-ordered: logging order
            for name, vals in gathered.items():
                ordered = [vals[k] for k in order]
                if name in (SIM_TIME, SAMPLE) or _is_index(batches, name):
                    cols[name] = np.asarray(ordered)
                else:
                    cols[name] = _decode_rows(ordered)
        cols.update(static.get(entity, {}))
        result[entity] = cols
    return result


def _is_index(batches: list, name: str) -> bool:
    import pyarrow as pa

    for b in batches:
        if name in b.schema.names:
            typ = b.schema.field(name).type
            return (
                pa.types.is_duration(typ) or pa.types.is_integer(typ) or pa.types.is_timestamp(typ)
            )
    return False


def _column_values(col: Any) -> list:
    import pyarrow as pa

    typ = col.type
    if pa.types.is_duration(typ):
        ns = col.cast(pa.int64()).to_numpy(zero_copy_only=False)
        return list(ns.astype(np.float64) / 1e9)
    if pa.types.is_timestamp(typ):
        return list(col.cast(pa.int64()).to_numpy(zero_copy_only=False))
    return col.to_pylist()


def _decode_rows(rows: list) -> Any:
    """Rows of instance lists → an array when numeric and rectangular, else the lists themselves."""
    if not rows:
        return np.empty((0,))
    sample = next((r for r in rows if r), None)
    if sample is None or not _numeric(sample):
        return rows
    try:
        return np.asarray(rows, dtype=np.float64)
    except ValueError:  # ragged
        return [np.asarray(r, dtype=np.float64) for r in rows]


def _numeric(x: Any) -> bool:
    while isinstance(x, list) and x:
        x = x[0]
    return isinstance(x, (int, float)) and not isinstance(x, bool)
