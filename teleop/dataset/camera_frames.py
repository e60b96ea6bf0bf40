"""A dataset's camera frames: an episode's scene rendered from a model camera, one frame per row.

An episode file holds no simulator state, but it does not need to: the cell starts at its
``home`` keyframe (arm at home, boxes on the table) and the recorded actions, replayed through a
fresh cell (as :func:`teleop.dataset.replay.replay_actions` does), move the arm and the held box
exactly as the session did. Frame ``k`` is the scene at the start of tick ``k + 1``, the state
that row ``k``'s ``observation.*`` describes: frame 0 before any action, frame ``k`` after the
actions of rows ``0 .. k - 1``. The replay is checked against the recorded joint angles and
suction on every frame, so a frame never shows another motion than the row's.

Rendering is :class:`~teleop.sim.render.CellRenderer` in its fast mode (no shadows, reflections or
multisampling: OSMesa renders on the CPU, and a dataset has a frame every 10 ms).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teleop.dataset.episode import Episode, EpisodeError

if TYPE_CHECKING:  # pragma: no cover
    from teleop.sim.robot import RobotSpec

__all__ = [
    "DEFAULT_CAMERA_SIZE",
    "REPLAY_TOLERANCE_RAD",
    "DatasetCamera",
    "PixelStats",
    "check_camera",
    "episode_frames",
    "parse_camera_size",
]

DEFAULT_CAMERA_SIZE = (320, 240)
"""Width and height [px] of a dataset camera's frames unless told otherwise."""
REPLAY_TOLERANCE_RAD = 1e-3
"""The largest joint angle difference between the replay and the record that a frame may show
(1 mm at 1 m of reach: below a pixel at 320 x 240)."""


@dataclass(frozen=True)
class DatasetCamera:
    """A model camera recorded into a dataset as ``observation.images.<name>``.

    Attributes:
        name: the camera's name in the cell model (``overview`` in ``models/cell.xml``).
        width, height: the frame size [px]; multiples of 16 (the encoder's macro block, so the
            video has exactly this size), at most the model's offscreen buffer.
    """

    name: str
    width: int = DEFAULT_CAMERA_SIZE[0]
    height: int = DEFAULT_CAMERA_SIZE[1]

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name:
            raise EpisodeError(f"camera {self.name!r}: expected a model camera's name")
        for what, v in (("width", self.width), ("height", self.height)):
            if not (isinstance(v, int) and v >= 16 and v % 16 == 0):
                raise EpisodeError(f"camera {what} {v!r}: expected a multiple of 16 px, >= 16")

    @property
    def key(self) -> str:
        """The dataset feature: ``observation.images.<name>``."""
        return f"observation.images.{self.name}"


def parse_camera_size(text: str) -> tuple[int, int]:
    """``"WxH"`` → (width, height) [px], multiples of 16.

    Raises:
        ValueError: anything else (the message says what was expected).
    """
    parts = text.lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise ValueError(f"expected WIDTHxHEIGHT in px (e.g. 320x240), got {text!r}") from None
    if min(w, h) < 16 or w % 16 or h % 16:
        raise ValueError(f"expected a width and height that are multiples of 16 px, got {text!r}")
    return w, h


def check_camera(robot: RobotSpec | str | None, camera: DatasetCamera, *, render: bool) -> None:
    """Fail before any work when ``camera`` cannot be rendered for ``robot``'s cell: no such
    camera, a size over the offscreen buffer, and (``render``) no OpenGL context.

    Raises:
        RenderError: naming the camera and what is wrong (the cameras there are, how to get a
            GL context).
    """
    import mujoco

    from teleop.sim.arm_model import load_model
    from teleop.sim.render import CellRenderer, RenderError
    from teleop.sim.robot import load_robot

    spec = load_robot(robot)
    model = load_model(spec.cell_mjcf)
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera.name) < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise RenderError(
            f"no camera {camera.name!r} in the cell model of {spec.name!r}; cameras: {names}"
        )
    offw, offh = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
    if camera.width > offw or camera.height > offh:
        raise RenderError(
            f"camera {camera.name!r}: {camera.width}x{camera.height} px is larger than the "
            f"cell model's offscreen buffer {offw}x{offh}"
        )
    if render:
        CellRenderer(
            model, width=camera.width, height=camera.height, camera=camera.name, fast=True
        ).close()


def episode_frames(
    ep: Episode, camera: DatasetCamera, *, tolerance_rad: float = REPLAY_TOLERANCE_RAD
) -> Iterator[NDArray[np.uint8]]:
    """The episode's frames from ``camera``: ``len(ep)`` (height, width, 3) uint8 RGB images,
    frame ``k`` the scene at the start of tick ``k + 1`` (row ``k``'s observation).

    Raises:
        EpisodeError: the replay departs from the record (joint angles by more than
            ``tolerance_rad``, or the suction holds where the record does not), naming the frame.
        RenderError: the camera or size is wrong, or no OpenGL context.
    """
    from teleop.sim.cell import Cell
    from teleop.sim.render import CellRenderer

    cell = Cell(ep.robot)
    nj = cell.n_joints
    if nj != ep.n_joints:
        raise EpisodeError(f"episode of {ep.n_joints} joints; robot {ep.robot!r} has {nj}")
    n_phys = round(ep.period_s / cell.physics_dt_s)
    if n_phys < 1 or abs(n_phys * cell.physics_dt_s - ep.period_s) > 1e-9:
        raise EpisodeError(f"camera frames: {ep.period_s} s is not a whole number of physics steps")
    where = f"camera frames of the {ep.robot} episode"

    def check(k: int, q: NDArray[np.float64], holding: bool) -> None:
        dev = float(np.max(np.abs(cell.arm_q() - q)))
        if dev > tolerance_rad or (cell.attached() is not None) != holding:
            raise EpisodeError(
                f"{where}: frame {k}: the replay of the actions departs from the record "
                f"(joints by {dev:.2e} rad, suction {cell.attached() is not None} against "
                f"{holding}); the episode does not start from the cell's home keyframe or was "
                "not recorded from this cell"
            )

    actions = ep.action()
    with CellRenderer(
        cell.model, width=camera.width, height=camera.height, camera=camera.name, fast=True
    ) as renderer:
        check(0, ep.start_q_rad, bool(ep.start_holding))
        yield renderer.render(cell.data)
        holding = cell.attached() is not None
        for k in range(len(ep) - 1):
            want = bool(actions[k, nj] >= 0.5)
            if want and not holding:
                cell.suction_on()
            elif holding and not want:
                cell.suction_off()
            holding = want
            cell.set_arm_target(actions[k, :nj])
            cell.step(n_phys)
            check(k + 1, ep.q_rad[k], bool(ep.holding[k]))
            yield renderer.render(cell.data)


class PixelStats:
    """LeRobot's per-channel statistics of RGB frames (values scaled to [0, 1], shape
    (3, 1, 1)), exact: every pixel counts, through a 256-bin histogram per channel."""

    def __init__(self) -> None:
        self.hist = np.zeros((3, 256), dtype=np.int64)
        self.frames = 0
        self._offset = (np.arange(3, dtype=np.int64) * 256)[None, :]

    def add(self, frame: NDArray[np.uint8]) -> None:
        """Count one (H, W, 3) uint8 frame."""
        px = frame.reshape(-1, 3).astype(np.int64) + self._offset
        self.hist += np.bincount(px.reshape(-1), minlength=768).reshape(3, 256)
        self.frames += 1

    def merge(self, other: PixelStats) -> None:
        self.hist += other.hist
        self.frames += other.frames

    def stats(self, quantiles: tuple[float, ...]) -> dict[str, NDArray]:
        """min, max, mean, std, count (frames), and ``q01``... as ``numpy.quantile`` (linear)
        gives them over every pixel of the channel."""
        values = np.arange(256, dtype=np.float64) / 255.0
        n = self.hist.sum(axis=1)
        if self.frames == 0 or np.any(n == 0):
            raise EpisodeError("pixel statistics of no frame")
        cum = np.cumsum(self.hist, axis=1)
        mean = (self.hist * values).sum(axis=1) / n
        var = (self.hist * (values[None, :] - mean[:, None]) ** 2).sum(axis=1) / n

        def at(c: int, i: NDArray[np.int64]) -> NDArray[np.float64]:
            """The i-th smallest value of channel c (0-based)."""
            return values[np.searchsorted(cum[c], i, side="right")]

        def shaped(v: ArrayLike) -> NDArray:
            return np.asarray(v, dtype=np.float64).reshape(3, 1, 1)

        nz = [np.flatnonzero(self.hist[c]) for c in range(3)]
        out: dict[str, NDArray] = {
            "min": shaped([values[z[0]] for z in nz]),
            "max": shaped([values[z[-1]] for z in nz]),
            "mean": shaped(mean),
            "std": shaped(np.sqrt(var)),
            "count": np.array([self.frames], dtype=np.int64),
        }
        for q in quantiles:
            qs = []
            for c in range(3):
                h = (n[c] - 1) * q
                lo, hi = int(np.floor(h)), int(np.ceil(h))
                a, b = at(c, np.array([lo, hi]))
                qs.append(a + (h - lo) * (b - a))
            out[f"q{round(q * 100):02d}"] = shaped(qs)
        return out
