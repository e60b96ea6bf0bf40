"""One session, tick by tick, as a learner needs it: an :class:`Episode`, saved as a ``.npz``.

An episode is the control loop's :class:`~teleop.control.loop.Trace` (joint angles, speeds and
targets, the TCP pose and the commanded twist, the command and the controller's status, whether
the suction cup holds a box) plus the gesture the spotter reported, the robot, the task and the
control period. ``glove-teleop demo --episode FILE`` and ``run --episode FILE`` write one;
``glove-teleop export`` turns episodes into a dataset. The file layout is in docs/file-formats.md
(episode files).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from glove.atomic import atomic_write
from glove.io.archive import read_npz
from glove.validation import loads_json
from teleop.control.loop import TIME_EPS_S, Trace
from teleop.errors import TeleopError

__all__ = ["EPISODE_FORMAT", "EPISODE_VERSION", "Episode", "EpisodeError", "episode_from_trace"]

EPISODE_FORMAT = "glove-teleop-episode"
"""The ``format`` of an episode file's ``meta``."""
EPISODE_VERSION = 1
MAX_EPISODE_BYTES = 2**30
"""The largest uncompressed episode read (1 GiB: hours of 100 Hz ticks)."""
"""The layout version of an episode file."""

_ARRAYS = ("t_s", "q_rad", "qd_rad_s", "q_target_rad", "twist", "tcp_pos_m", "tcp_quat_wxyz")


class EpisodeError(TeleopError):
    """An episode file that cannot be read, or episodes that do not fit together."""


@dataclass
class Episode:
    """One session's per-tick record; row ``k`` is control tick ``k + 1``.

    Attributes:
        robot: the arm's name (:class:`~teleop.sim.robot.RobotSpec`).
        joint_names: the arm's joints, in the order of the joint columns.
        task: what the operator did, in words (the dataset's task).
        period_s: the control tick [s].
        t_s: (n,) session time [s] at the end of each tick.
        q_rad, qd_rad_s: (n, joints) measured joint angles [rad] and speeds [rad/s] after each
            tick.
        q_target_rad: (n, joints) the joint position targets sent to the servos during each tick.
        twist: (n, 6) the commanded TCP twist during each tick: linear [m/s], angular [rad/s].
        tcp_pos_m, tcp_quat_wxyz: (n, 3), (n, 4) the TCP pose after each tick.
        holding: (n,) whether the suction cup holds a box during (and after) each tick.
        command: (n,) the command in force during each tick (its label).
        gesture: (n,) the gesture the spotter reported last when each tick started, or None.
        status: (n,) the controller's status after each tick (its name).
        start_q_rad, start_qd_rad_s, start_tcp_pos_m, start_tcp_quat_wxyz, start_holding: the
            robot before the first tick.
        meta: anything else worth keeping (seed, user, success, the source); JSON values.
    """

    robot: str
    joint_names: tuple[str, ...]
    task: str
    period_s: float
    t_s: NDArray[np.float64]
    q_rad: NDArray[np.float64]
    qd_rad_s: NDArray[np.float64]
    q_target_rad: NDArray[np.float64]
    twist: NDArray[np.float64]
    tcp_pos_m: NDArray[np.float64]
    tcp_quat_wxyz: NDArray[np.float64]
    holding: NDArray[np.bool_]
    command: list[str]
    gesture: list[str | None]
    status: list[str]
    start_q_rad: NDArray[np.float64]
    start_qd_rad_s: NDArray[np.float64]
    start_tcp_pos_m: NDArray[np.float64]
    start_tcp_quat_wxyz: NDArray[np.float64]
    start_holding: bool
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    # -- the frames a dataset holds ------------------------------------------------------------
    def observed(self) -> dict[str, NDArray[np.float64]]:
        """The robot at the start of each tick (row ``k``: before tick ``k + 1``, so row 0 is the
        start), as a learner observes it before acting: ``q``, ``qd``, ``tcp`` (position and
        quaternion wxyz, (n, 7)) and ``holding`` (0/1)."""
        tcp = np.hstack((self.tcp_pos_m, self.tcp_quat_wxyz))
        start_tcp = np.concatenate((self.start_tcp_pos_m, self.start_tcp_quat_wxyz))
        return {
            "q": _shift(self.start_q_rad, self.q_rad),
            "qd": _shift(self.start_qd_rad_s, self.qd_rad_s),
            "tcp": _shift(start_tcp, tcp),
            "holding": _shift(np.array(float(self.start_holding)), self.holding.astype(np.float64)),
        }

    def action(self) -> NDArray[np.float64]:
        """(n, joints + 1) what each tick did: the joint targets sent to the servos, then the
        suction (1: holding a box during the tick). Replayed through a fresh cell of the same
        robot (:func:`teleop.dataset.replay.replay_actions`) they give the recorded TCP path."""
        return np.hstack((self.q_target_rad, self.holding.astype(np.float64)[:, None]))

    # -- the file -----------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the episode to ``path`` (a compressed ``.npz``, atomically; layout in
        docs/file-formats.md)."""
        path = Path(path)
        commands, command_idx = _vocabulary(self.command)
        gestures, gesture_idx = _vocabulary([g for g in self.gesture], none=True)
        statuses, status_idx = _vocabulary(self.status)
        meta = {
            "format": EPISODE_FORMAT,
            "version": EPISODE_VERSION,
            "robot": self.robot,
            "joint_names": list(self.joint_names),
            "task": self.task,
            "period_s": self.period_s,
            "start_holding": bool(self.start_holding),
            "meta": self.meta,
        }
        with atomic_write(path) as fh:
            np.savez_compressed(
                fh,
                meta=np.array(json.dumps(meta, sort_keys=True)),
                **{name: getattr(self, name) for name in _ARRAYS},
                holding=self.holding.astype(np.bool_),
                command=command_idx,
                command_names=np.array(commands, dtype=np.str_),
                gesture=gesture_idx,
                gesture_names=np.array(gestures, dtype=np.str_),
                status=status_idx,
                status_names=np.array(statuses, dtype=np.str_),
                start_q_rad=self.start_q_rad,
                start_qd_rad_s=self.start_qd_rad_s,
                start_tcp_pos_m=self.start_tcp_pos_m,
                start_tcp_quat_wxyz=self.start_tcp_quat_wxyz,
            )
        return path

    @classmethod
    def load(cls, path: str | Path) -> Episode:
        """Read an episode file written by :meth:`save`.

        Raises:
            EpisodeError: not an episode file (or a newer layout), naming the file and what is
                wrong.
        """
        path = Path(path)
        # a FIFO, a zip bomb, a pickle or a damaged zip: one EpisodeError naming the file
        data = read_npz(
            path,
            EpisodeError,
            noun="episode",
            max_bytes=MAX_EPISODE_BYTES,
            unreadable="not a readable episode file",
        )
        if "meta" not in data:
            raise EpisodeError(f"{path}: missing array 'meta'; not a glove-teleop episode file")
        meta = loads_json(str(data["meta"]), str(path), EpisodeError, refusal="meta is not JSON")
        if not isinstance(meta, dict):
            raise EpisodeError(
                f"{path}: meta is not a JSON object; not a glove-teleop episode file"
            )
        try:
            if meta.get("format") != EPISODE_FORMAT:
                raise EpisodeError(f"{path}: not a glove-teleop episode file")
            if meta.get("version") != EPISODE_VERSION:
                raise EpisodeError(
                    f"{path}: episode layout version {meta.get('version')!r}; this glove-teleop "
                    f"reads version {EPISODE_VERSION}"
                )
            names = {
                k: [str(s) for s in data[f"{k}_names"]] for k in ("command", "gesture", "status")
            }
            gesture_idx = data["gesture"].astype(np.int64)
            ep = cls(
                robot=str(meta["robot"]),
                joint_names=tuple(str(j) for j in meta["joint_names"]),
                task=str(meta["task"]),
                period_s=float(meta["period_s"]),
                **{name: np.asarray(data[name], dtype=np.float64) for name in _ARRAYS},
                holding=np.asarray(data["holding"], dtype=np.bool_),
                command=[names["command"][i] for i in data["command"]],
                gesture=[None if i < 0 else names["gesture"][i] for i in gesture_idx],
                status=[names["status"][i] for i in data["status"]],
                start_q_rad=np.asarray(data["start_q_rad"], dtype=np.float64),
                start_qd_rad_s=np.asarray(data["start_qd_rad_s"], dtype=np.float64),
                start_tcp_pos_m=np.asarray(data["start_tcp_pos_m"], dtype=np.float64),
                start_tcp_quat_wxyz=np.asarray(data["start_tcp_quat_wxyz"], dtype=np.float64),
                start_holding=bool(meta["start_holding"]),
                meta=dict(meta.get("meta") or {}),
            )
        except EpisodeError:
            raise
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise EpisodeError(
                f"{path}: a broken episode file ({type(exc).__name__}: {exc})"
            ) from None
        ep.check(where=str(path))
        return ep

    def check(self, *, where: str = "episode") -> None:
        """Raises EpisodeError when the columns do not fit together (lengths, shapes)."""
        n, j = len(self.t_s), self.n_joints
        shapes = {
            "q_rad": (n, j),
            "qd_rad_s": (n, j),
            "q_target_rad": (n, j),
            "twist": (n, 6),
            "tcp_pos_m": (n, 3),
            "tcp_quat_wxyz": (n, 4),
            "holding": (n,),
            "start_q_rad": (j,),
            "start_qd_rad_s": (j,),
            "start_tcp_pos_m": (3,),
            "start_tcp_quat_wxyz": (4,),
        }
        for name, shape in shapes.items():
            got = np.shape(getattr(self, name))
            if got != shape:
                raise EpisodeError(f"{where}: {name} has shape {got}, expected {shape}")
        for name in ("command", "gesture", "status"):
            if len(getattr(self, name)) != n:
                raise EpisodeError(f"{where}: {name} has {len(getattr(self, name))} rows, not {n}")
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise EpisodeError(f"{where}: period_s must be > 0, got {self.period_s!r}")


def episode_from_trace(
    trace: Trace,
    *,
    robot: str,
    joint_names: Sequence[str],
    task: str,
    period_s: float,
    spots: Sequence[tuple[float, str | None]] = (),
    meta: dict[str, Any] | None = None,
) -> Episode:
    """The episode of a control loop's trace.

    Args:
        spots: the reported gesture's changes ``(session time, gesture or None)``
            (:attr:`SessionResult.spots`); the gesture of a tick is the last one reported at or
            before its start (as the command in force: a sample at ``s`` reaches the tick that
            starts at ``s``).
    """
    n = len(trace.t_s)
    gesture: list[str | None] = [None] * n
    if spots and n:
        times = np.array([s for s, _ in spots], dtype=np.float64)
        starts = trace.t_s - period_s
        idx = np.searchsorted(times, starts + TIME_EPS_S, side="right") - 1
        gesture = [None if i < 0 else spots[i][1] for i in idx]
    start = trace.start
    ep = Episode(
        robot=robot,
        joint_names=tuple(joint_names),
        task=task,
        period_s=float(period_s),
        t_s=trace.t_s,
        q_rad=trace.q_rad,
        qd_rad_s=trace.qd_rad_s,
        q_target_rad=trace.q_target_rad,
        twist=trace.twist,
        tcp_pos_m=trace.tcp_pos_m,
        tcp_quat_wxyz=trace.tcp_quat_wxyz,
        holding=np.array([a is not None for a in trace.attached], dtype=np.bool_),
        command=[c.label for c in trace.command],
        gesture=gesture,
        status=[s.name for s in trace.status],
        start_q_rad=start.q_rad,
        start_qd_rad_s=start.qd_rad_s,
        start_tcp_pos_m=start.tcp_pos_m,
        start_tcp_quat_wxyz=start.tcp_quat_wxyz,
        start_holding=start.attached is not None,
        meta=dict(meta or {}),
    )
    ep.check()
    return ep


def _shift(first: NDArray[np.float64], rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """``first`` then every row of ``rows`` but the last."""
    first = np.asarray(first, dtype=np.float64).reshape((1, *rows.shape[1:]))
    return np.concatenate((first, rows[:-1]), axis=0)


def _vocabulary(values: Sequence[str | None], *, none: bool = False) -> tuple[list[str], NDArray]:
    """The distinct values in order of appearance and each value's index (-1 for None)."""
    names: list[str] = []
    where: dict[str, int] = {}
    idx = np.empty(len(values), dtype=np.int16)
    for k, v in enumerate(values):
        if v is None:
            if not none:
                raise EpisodeError("episode: a missing value in a column that has none")
            idx[k] = -1
            continue
        if v not in where:
            where[v] = len(names)
            names.append(v)
        idx[k] = where[v]
    return names, idx
