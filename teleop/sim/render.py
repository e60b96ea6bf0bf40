"""Offscreen pictures of the cell: MuJoCo's ``Renderer`` in a context manager that closes it.

Headless machines render on the CPU through OSMesa: install the system library (Debian:
``apt-get install libosmesa6``) and set ``MUJOCO_GL=osmesa`` before mujoco is first imported (the
entry points do this when no display is set). The renderer is closed explicitly, because its
finaliser fails at interpreter exit.
"""

from __future__ import annotations

import os
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from glove.atomic import atomic_write
from teleop.errors import TeleopError

__all__ = ["CellRenderer", "OrbitCamera", "RenderError", "write_png"]

DEFAULT_CAMERA = "overview"
"""The fixed camera of ``models/cell.xml``, framing the table, the tray and the arm."""


class RenderError(TeleopError):
    """No OpenGL context could be made, or a camera or size is wrong."""


@dataclass(frozen=True)
class OrbitCamera:
    """A free camera orbiting a point, for pictures framed tighter than the model's cameras.

    Attributes:
        lookat: the point looked at [m, world].
        distance: from that point [m].
        azimuth, elevation: the viewing direction [deg] (MuJoCo's ``mjvCamera`` convention).
    """

    lookat: tuple[float, float, float]
    distance: float
    azimuth: float
    elevation: float

    def to_mjv(self) -> Any:
        import mujoco

        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = self.lookat
        cam.distance = self.distance
        cam.azimuth = self.azimuth
        cam.elevation = self.elevation
        return cam


class CellRenderer:
    """Renders RGB frames of a MuJoCo model from one of its cameras.

    Args:
        model: the ``mujoco.MjModel`` (e.g. ``Cell().model``).
        width, height: the frame size [px]; at most the model's offscreen buffer
            (``<visual><global offwidth/offheight>``, 640 x 480 by default).
        camera: a camera name of the model, or an :class:`OrbitCamera`.
        fast: no shadows, reflections or multisampling: on OSMesa a 320 x 240 frame of the cell
            then takes ~14 ms instead of ~220 ms (the 4096 px shadow map is most of the cost).

    Raises:
        RenderError: a bad camera or size, or no OpenGL context (the message says how to get one).
    """

    def __init__(
        self,
        model,
        *,
        width: int = 640,
        height: int = 480,
        camera: str | OrbitCamera = DEFAULT_CAMERA,
        fast: bool = False,
    ) -> None:
        import mujoco

        self._camera: Any = camera.to_mjv() if isinstance(camera, OrbitCamera) else camera
        if (
            isinstance(camera, str)
            and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0
        ):
            names = [model.camera(i).name for i in range(model.ncam)]
            raise RenderError(f"no camera {camera!r} in the model; cameras: {names}")
        offw, offh = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
        if not (0 < width <= offw and 0 < height <= offh):
            raise RenderError(
                f"frame {width}x{height} px does not fit the model's offscreen buffer "
                f"{offw}x{offh} "
                "(raise <visual><global offwidth offheight> in the MJCF)"
            )
        samples = int(model.vis.quality.offsamples)
        if fast:  # the context reads it when made; the model is left as it was
            model.vis.quality.offsamples = 0
        try:
            self._renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:  # mujoco raises several types for a missing GL backend
            raise RenderError(
                f"no OpenGL context for offscreen rendering ({exc}); on a headless machine install "
                "OSMesa (apt-get install libosmesa6) and set MUJOCO_GL=osmesa"
            ) from None
        finally:
            model.vis.quality.offsamples = samples
        if fast:
            flags = self._renderer.scene.flags
            flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self.camera = camera

    def render(self, data) -> NDArray[np.uint8]:
        """One frame of ``data``'s current state: (height, width, 3) uint8 RGB."""
        self._renderer.update_scene(data, camera=self._camera)
        return np.asarray(self._renderer.render(), dtype=np.uint8).copy()

    def close(self) -> None:
        """Release the GL context. Idempotent."""
        r = getattr(self, "_renderer", None)
        if r is not None:
            r.close()
            self._renderer = None

    def __enter__(self) -> CellRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def write_png(path: str | os.PathLike[str], rgb: NDArray[np.uint8]) -> Path:
    """Write an (H, W, 3) uint8 image as an 8-bit RGB PNG, atomically."""
    img = np.asarray(rgb)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
        raise RenderError(
            f"write_png: expected an (H, W, 3) uint8 image, got {img.dtype} {img.shape}"
        )
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[row].tobytes() for row in range(h))

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body))
            + kind
            + body
            + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
        )

    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )
    out = Path(path)
    with atomic_write(out, "wb") as f:
        f.write(png)
    return out
