"""The end-to-end golden case: a committed glove recording → a spotter trained from a fixed seed →
commands → the TCP trajectory, compared with a stored one (``tests/golden/e2e/``).

The recording is the glove stream of the simulated operator doing ``pick-place`` (user
:data:`E2E_USER`, seed :data:`E2E_SEED`, with its ground truth), so the replay puts the box on the
tray. The replay goes through :class:`~teleop.session.Session` with a ``ReplaySource``, the demo's
spotter (:func:`~teleop.operator.demo.train_demo_spotter`, seed :data:`E2E_SEED`), Table I and the
demo's jogging settings. A change in the spotter's training, its decisions, the command map, the
controller or the cell changes the trajectory; the simulator only matters when the file is remade.

Trace file (``.npz``, ``allow_pickle=False``): ``format`` = ``glove-teleop-e2e-trace``,
``version`` = 1; ``spot_t_s`` (k,), ``spot_gesture`` (k,) ("" = none): the reported gesture's
changes; ``t_s`` (n,), ``tcp_pos_m`` (n, 3), ``tcp_quat_wxyz`` (n, 4), ``attached`` (n,) every
:data:`DECIMATE`-th control tick and the last.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from glove.atomic import atomic_write
from glove.io.recording import Recording
from teleop.control.trajectory import Tolerance
from teleop.errors import TeleopError

__all__ = ["DECIMATE", "E2E_SEED", "E2E_USER", "E2ETrace", "make_e2e_recording", "replay_e2e"]

E2E_SEED = 0
E2E_USER = 1
DECIMATE = 5
TRACE_FORMAT = "glove-teleop-e2e-trace"
TRACE_VERSION = 1


@dataclass(frozen=True, eq=False)
class E2ETrace:
    """What a replay did: the spotter's reported changes and the decimated TCP path."""

    spot_t_s: NDArray[np.float64]
    spot_gesture: tuple[str, ...]
    t_s: NDArray[np.float64]
    tcp_pos_m: NDArray[np.float64]
    tcp_quat_wxyz: NDArray[np.float64]
    attached: tuple[str, ...]

    def differences(self, other: E2ETrace, tol: Tolerance | None = None) -> list[str]:
        """What differs from ``other`` beyond ``tol``, stage by stage (empty when they agree)."""
        tol = tol or Tolerance()
        out: list[str] = []
        if self.spot_gesture != other.spot_gesture or not np.allclose(
            self.spot_t_s, other.spot_t_s, rtol=0, atol=1e-9
        ):
            n = min(len(self.spot_gesture), len(other.spot_gesture))
            i = next(
                (
                    k
                    for k in range(n)
                    if self.spot_gesture[k] != other.spot_gesture[k]
                    or abs(self.spot_t_s[k] - other.spot_t_s[k]) > 1e-9
                ),
                n,
            )
            out.append(
                f"spotting differs from change {i}: {len(self.spot_gesture)} vs "
                f"{len(other.spot_gesture)} changes of the reported gesture"
            )
        if self.t_s.shape != other.t_s.shape:
            out.append(f"time base differs: {self.t_s.shape[0]} rows vs {other.t_s.shape[0]}")
            return out
        dp = np.linalg.norm(self.tcp_pos_m - other.tcp_pos_m, axis=1)
        if dp.size and dp.max() > tol.pos_m:
            i = int(dp.argmax())
            out.append(
                f"TCP position differs by {dp[i] * 1e3:.4f} mm at t = {self.t_s[i]:.2f} s "
                f"(tolerance {tol.pos_m * 1e3} mm)"
            )
        dots = np.clip(np.abs(np.sum(self.tcp_quat_wxyz * other.tcp_quat_wxyz, axis=1)), 0, 1)
        ang = 2.0 * np.arccos(dots)
        if ang.size and ang.max() > tol.angle_rad:
            i = int(ang.argmax())
            out.append(
                f"TCP orientation differs by {ang[i]:.2e} rad at t = {self.t_s[i]:.2f} s "
                f"(tolerance {tol.angle_rad})"
            )
        bad = [
            i for i, (a, b) in enumerate(zip(self.attached, other.attached, strict=True)) if a != b
        ]
        if bad:
            out.append(f"attached differs at t = {self.t_s[bad[0]]:.2f} s ({len(bad)} rows)")
        return out

    def save(self, path: str | os.PathLike) -> None:
        """Write the ``.npz`` atomically."""
        with atomic_write(Path(path)) as f:
            np.savez_compressed(
                f,
                format=np.str_(TRACE_FORMAT),
                version=np.int64(TRACE_VERSION),
                spot_t_s=self.spot_t_s,
                spot_gesture=np.array(self.spot_gesture, dtype=np.str_),
                t_s=self.t_s,
                tcp_pos_m=self.tcp_pos_m,
                tcp_quat_wxyz=self.tcp_quat_wxyz,
                attached=np.array(self.attached, dtype=np.str_),
            )

    @classmethod
    def load(cls, path: str | os.PathLike) -> E2ETrace:
        """Read a trace written by :meth:`save`.

        Raises:
            TeleopError: not a trace file, another version, or a missing field.
        """
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (OSError, ValueError) as exc:
            raise TeleopError(f"e2e trace {path}: cannot read it as .npz ({exc})") from None
        if str(d.get("format", "")) != TRACE_FORMAT or int(d.get("version", -1)) != TRACE_VERSION:
            raise TeleopError(
                f"e2e trace {path}: expected format {TRACE_FORMAT!r} version {TRACE_VERSION}"
            )
        need = ("spot_t_s", "spot_gesture", "t_s", "tcp_pos_m", "tcp_quat_wxyz", "attached")
        missing = [k for k in need if k not in d]
        if missing:
            raise TeleopError(f"e2e trace {path}: missing field(s) {', '.join(missing)}")
        return cls(
            d["spot_t_s"].astype(np.float64),
            tuple(str(g) for g in d["spot_gesture"]),
            d["t_s"].astype(np.float64),
            d["tcp_pos_m"].astype(np.float64),
            d["tcp_quat_wxyz"].astype(np.float64),
            tuple(str(a) for a in d["attached"]),
        )


def make_e2e_recording() -> Recording:
    """The simulated operator's glove stream of ``pick-place`` (user/seed of the golden case)."""
    from teleop.operator.demo import demo_user, run_demo, train_demo_spotter
    from teleop.operator.tasks import task_by_name

    user = demo_user(E2E_USER)
    spotter, _, _ = train_demo_spotter(user, E2E_SEED)
    result = run_demo(task_by_name("pick-place"), user, spotter, seed=E2E_SEED)
    if not result.task_success or result.truth is None:
        raise TeleopError("make_e2e_recording: the operator's pick-place failed; not a golden case")
    return result.truth


def replay_e2e(recording_path: str | os.PathLike) -> E2ETrace:
    """Replay the recording through the whole pipeline with a freshly trained spotter."""
    from glove.io.replay import ReplaySource
    from teleop.commands import CommandMap
    from teleop.control import JogConfig, JogController
    from teleop.operator.demo import JOG_SPEED_MPS, demo_user, train_demo_spotter
    from teleop.session import Session
    from teleop.sim.cell import Cell

    spotter, _, _ = train_demo_spotter(demo_user(E2E_USER), E2E_SEED)
    cell = Cell()
    controller = JogController(cell, JogConfig(linear_speed_mps=JOG_SPEED_MPS))
    attached: list[str] = []
    with ReplaySource(recording_path) as source:
        session = Session(
            source,
            spotter,
            CommandMap.paper(),
            controller,
            cell,
            listeners=[lambda tick: attached.append(tick.attached or "")],
        )
        result = session.run()
    n = len(result.tick_t_s)
    idx = np.unique(np.r_[np.arange(DECIMATE - 1, n, DECIMATE), n - 1])
    return E2ETrace(
        np.array([t for t, _ in result.spots], dtype=np.float64),
        tuple(g or "" for _, g in result.spots),
        result.tick_t_s[idx].copy(),
        result.tcp_pos_m[idx].copy(),
        result.tcp_quat_wxyz[idx].copy(),
        tuple(attached[i] for i in idx),
    )
