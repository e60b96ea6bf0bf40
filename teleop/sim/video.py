"""MP4 video of the cell from the model camera: :class:`CellVideo` renders, :class:`VideoWriter`
encodes.

Encoding uses the optional extra ``video`` (``pip install 'glove-teleop[video]'``:
``imageio-ffmpeg``, which ships its own ffmpeg binary, so nothing else needs installing).
Rendering is :class:`~teleop.sim.render.CellRenderer` (headless: OSMesa, ``MUJOCO_GL=osmesa``).
The file is written as ``NAME.partial.mp4`` and renamed when closed, so a half-written video
never has the final name.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from teleop.sim.render import DEFAULT_CAMERA, CellRenderer, RenderError

__all__ = ["DEFAULT_FPS", "CellVideo", "VideoError", "VideoWriter", "require_encoder"]

DEFAULT_FPS = 30.0
"""Frames per second of simulated time."""

EXTRA = "pip install 'glove-teleop[video]'  (imageio-ffmpeg)"
"""How to get the encoder, for the error message."""


class VideoError(RenderError):
    """No encoder (the ``video`` extra is missing), or a bad frame, size or path."""


def _imageio_ffmpeg() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise VideoError(f"writing MP4 video needs the optional extra 'video': {EXTRA}") from None
    return imageio_ffmpeg


def require_encoder() -> None:
    """Raises VideoError naming the ``video`` extra when the encoder is not installed."""
    _imageio_ffmpeg()


class VideoWriter:
    """Writes (H, W, 3) uint8 RGB frames to an H.264 MP4 file.

    Args:
        path: the ``.mp4`` file (its folder must exist).
        width, height: the frame size [px] (multiples of 16 encode without rescaling).
        fps: frames per second.
        keyframe_interval: at most this many frames between two key frames (x264's ``-g``;
            default x264's own, 250), so that a reader seeking a frame decodes fewer before it.

    Raises:
        VideoError: the extra is missing, the folder does not exist, or a bad size or rate.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        width: int,
        height: int,
        fps: float = DEFAULT_FPS,
        keyframe_interval: int | None = None,
    ) -> None:
        ff = _imageio_ffmpeg()
        self.path = Path(path)
        if self.path.suffix.lower() != ".mp4":
            raise VideoError(f"video {self.path}: expected a .mp4 file name")
        if not self.path.parent.is_dir():
            raise VideoError(f"video {self.path}: folder {self.path.parent} does not exist")
        if width < 16 or height < 16 or not (0 < fps <= 240):
            raise VideoError(f"video {self.path}: bad size {width}x{height} px or rate {fps} fps")
        if keyframe_interval is not None and keyframe_interval < 1:
            raise VideoError(
                f"video {self.path}: keyframe_interval {keyframe_interval}, expected >= 1"
            )
        self.width, self.height, self.fps = int(width), int(height), float(fps)
        self.partial = self.path.with_name(self.path.stem + ".partial.mp4")
        self.frames = 0
        self._gen = ff.write_frames(
            str(self.partial),
            (self.width, self.height),
            fps=self.fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            macro_block_size=16,
            ffmpeg_log_level="error",
            output_params=[] if keyframe_interval is None else ["-g", str(int(keyframe_interval))],
        )
        self._gen.send(None)  # starts ffmpeg

    def append(self, frame: NDArray[np.uint8]) -> None:
        """Add one frame."""
        if self._gen is None:
            raise VideoError(f"video {self.path}: already closed")
        img = np.asarray(frame)
        if img.dtype != np.uint8 or img.shape != (self.height, self.width, 3):
            raise VideoError(
                f"video {self.path}: frame {self.frames} is {img.dtype} {img.shape}, expected "
                f"uint8 ({self.height}, {self.width}, 3)"
            )
        self._gen.send(np.ascontiguousarray(img))
        self.frames += 1

    def close(self, *, discard: bool = False) -> None:
        """Finish the file and give it its name (or delete it when ``discard``). Idempotent."""
        gen, self._gen = self._gen, None
        if gen is None:
            return
        try:
            gen.close()
        finally:
            if discard or self.frames == 0:
                self.partial.unlink(missing_ok=True)
            else:
                os.replace(self.partial, self.path)

    @property
    def duration_s(self) -> float:
        return self.frames / self.fps

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close(discard=exc_type is not None)


class CellVideo:
    """A video of a simulation: call :meth:`capture` after each step; it renders a frame whenever
    a frame time (``k / fps`` seconds of simulated time) has been reached.

    Args:
        model: the ``mujoco.MjModel`` (``Cell().model``).
        path: the ``.mp4`` file.
        fps, width, height, camera: the frame rate, size and model camera.
    """

    def __init__(
        self,
        model: Any,
        path: str | os.PathLike[str],
        *,
        fps: float = DEFAULT_FPS,
        width: int = 640,
        height: int = 480,
        camera: str = DEFAULT_CAMERA,
    ) -> None:
        self.writer = VideoWriter(path, width=width, height=height, fps=fps)
        try:
            self.renderer = CellRenderer(model, width=width, height=height, camera=camera)
        except BaseException:
            self.writer.close(discard=True)
            raise
        self._next_s = 0.0

    def capture(self, t_s: float, data: Any) -> int:
        """Frames for every frame time up to ``t_s`` [s] not yet written; how many were added."""
        added = 0
        if t_s + 1e-9 >= self._next_s:
            frame = self.renderer.render(data)
            while t_s + 1e-9 >= self._next_s:
                self.writer.append(frame)
                added += 1
                self._next_s = self.writer.frames / self.writer.fps
        return added

    @property
    def path(self) -> Path:
        return self.writer.path

    def close(self, *, discard: bool = False) -> None:
        """Close the renderer and finish the file. Idempotent."""
        try:
            self.renderer.close()
        finally:
            self.writer.close(discard=discard)

    def __enter__(self) -> CellVideo:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close(discard=exc_type is not None)
