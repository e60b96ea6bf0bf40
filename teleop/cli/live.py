"""Seeing a session while it runs: ``--spawn``, ``--connect ADDR``, ``--serve [PORT]``,
``--viewer mujoco``, and ``--video PATH.mp4`` (shared by ``run``, ``jog`` and ``demo``).

- ``--spawn`` starts a native Rerun viewer and streams to it; ``--connect ADDR`` streams to a
  running one (``rerun``, ``rerun --serve-web``); ``--serve [PORT]`` serves Rerun's web viewer on
  ``http://127.0.0.1:PORT`` (default 9090) while the session runs and prints the page to open
  (:class:`~teleop.recording.sinks.WebViewerServer`; loopback only: from another machine, tunnel
  it, e.g. ``ssh -L 9090:127.0.0.1:9090``). All go with or without ``--rrd`` and with each other,
  and the recording gets the same blueprint as the file (:func:`recorder_for`).
- ``--viewer mujoco`` opens MuJoCo's passive viewer on the cell, looking through the model's
  ``overview`` camera (:func:`use_model_camera`; MuJoCo's free camera would frame the whole
  model, the arm cropped behind the viewer's panels), and paces the simulation to real time, as
  mink's examples do (:class:`MujocoWindow`).
- ``--video PATH.mp4`` renders the model camera offscreen at 30 fps
  (:class:`~teleop.sim.video.CellVideo`).
- :func:`viewing_hint` is the printed command that opens a finished recording.

A window needs a display: without ``DISPLAY``/``WAYLAND_DISPLAY``, ``--spawn`` and ``--viewer
mujoco`` fail before any work with one line and exit status 2 (``--serve`` needs none). Headless
use without these options is unchanged.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from teleop.cli.common import UsageError

if TYPE_CHECKING:  # pragma: no cover
    from teleop.recording import Recorder
    from teleop.recording.sinks import ViewerTarget
    from teleop.sim.video import CellVideo

__all__ = [
    "Extras",
    "MujocoWindow",
    "add_live_arguments",
    "connect_url",
    "has_display",
    "open_video",
    "prepare_offscreen",
    "serve_port",
    "recorder_for",
    "rerun_command",
    "use_model_camera",
    "viewer_target",
    "viewing_hint",
]

DEFAULT_GRPC_PORT = 9876
"""The port of a Rerun viewer's gRPC server (``rerun`` without options)."""
SERVE_PORT = 9090
"""The web viewer's HTTP port of ``--serve`` without one (Rerun's default;
:data:`teleop.recording.sinks.SERVE_PORT`, not imported here: the parser stays light)."""


def serve_port(text: str) -> int:
    """The HTTP port of ``--serve PORT``: 1-65535."""
    if not text.strip().isdigit() or not 0 < int(text) < 65536:
        raise argparse.ArgumentTypeError(f"expected a port number 1-65535, got {text!r}")
    return int(text)


def add_live_arguments(parser: argparse.ArgumentParser, *, video: bool = True) -> None:
    """Add ``--spawn``, ``--connect``, ``--viewer`` (and ``--video``) to a subcommand."""
    parser.add_argument(
        "--spawn", action="store_true", help="start a Rerun viewer and stream the session to it"
    )
    parser.add_argument(
        "--connect",
        metavar="ADDR",
        type=connect_url,
        help="stream to a running Rerun viewer: rerun+http://HOST:PORT/proxy, HOST:PORT or PORT",
    )
    parser.add_argument(
        "--serve",
        metavar="PORT",
        nargs="?",
        const=SERVE_PORT,
        type=serve_port,
        help=(
            f"serve the session to a browser while it runs: Rerun's web viewer on "
            f"http://127.0.0.1:PORT (default {SERVE_PORT}; this machine only), the page printed"
        ),
    )
    parser.add_argument(
        "--viewer",
        choices=("mujoco",),
        help="mujoco: show the cell in MuJoCo's passive viewer, paced to real time (a display)",
    )
    if video:
        parser.add_argument(
            "--video",
            metavar="PATH.mp4",
            type=Path,
            help="render the model camera at 30 fps into an MP4 (extra 'video': imageio-ffmpeg)",
        )


def connect_url(text: str) -> str:
    """The gRPC URL of ``--connect``: a full ``rerun+http(s)://`` URL, ``HOST:PORT`` or ``PORT``."""
    text = text.strip()
    if text.startswith(("rerun://", "rerun+http://", "rerun+https://")):
        return text
    host, _, port = text.rpartition(":")
    host = host or "127.0.0.1"
    if not port.isdigit() or not 0 < int(port) < 65536 or "/" in host:
        raise argparse.ArgumentTypeError(
            f"expected rerun+http://HOST:PORT/proxy, HOST:PORT or PORT, got {text!r}"
        )
    return f"rerun+http://{host}:{int(port)}/proxy"


def has_display() -> bool:
    """Whether a window can be opened (an X or Wayland display is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _shell_path(path: Path, cwd: Path, *, command: bool = False) -> str:
    """``path`` as a shell word: relative to ``cwd`` when inside it, else as given; a ``command``
    without a folder gets ``./``, so that the shell does not look it up on PATH."""
    try:
        rel = path.relative_to(cwd)
    except ValueError:
        return shlex.quote(str(path))
    return shlex.quote(f"./{rel}" if command and rel.parent == Path(".") else str(rel))


def rerun_command(executable: str | None = None, cwd: Path | str | None = None) -> str:
    """The Rerun viewer as a command that runs as printed, whether or not the environment's
    ``bin`` is on PATH: the ``rerun`` executable beside the interpreter (``executable``, default
    ``sys.executable``; a venv's ``.venv/bin/rerun``), relative to ``cwd`` (default the current
    folder) when inside it; else the interpreter with ``-m rerun`` (rerun-sdk is a dependency)."""
    exe = Path(executable or sys.executable)
    here = Path(cwd) if cwd is not None else Path.cwd()
    # not exe.resolve(): a venv's python is a symlink to the base interpreter, whose folder has
    # no rerun
    exe = exe if exe.is_absolute() else here / exe
    for name in ("rerun", "rerun.exe"):
        candidate = exe.parent / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return _shell_path(candidate, here, command=True)
    return f"{_shell_path(exe, here, command=True)} -m rerun"


def viewing_hint(
    rrd: Path | str,
    *,
    display: bool | None = None,
    executable: str | None = None,
    cwd: Path | str | None = None,
) -> str:
    """The line that tells how to open the finished recording ``rrd``, as commands that run as
    printed (:func:`rerun_command`); without a display (``display`` defaults to
    :func:`has_display`) also Rerun's web viewer, which serves the file to a browser and prints
    the address to open."""
    here = Path(cwd) if cwd is not None else Path.cwd()
    rerun = rerun_command(executable, here)
    path = Path(rrd)
    path = path if path.is_absolute() else here / path
    file = _shell_path(path, here)
    # --bind: the viewer's servers listen on this machine only (Rerun's default is 0.0.0.0)
    hint = f"open the recording with: {rerun} --bind 127.0.0.1 {file}"
    if not (has_display() if display is None else display):
        hint += (
            f"; without a display: {rerun} --web-viewer --bind 127.0.0.1 {file} "
            "(and open the http://127.0.0.1 address it prints in a browser)"
        )
    return hint


def _need_display(option: str) -> None:
    if not has_display():
        raise UsageError(
            f"{option}: no display (DISPLAY and WAYLAND_DISPLAY are unset); on a headless machine "
            "use --rrd FILE, --connect ADDR or --video PATH.mp4"
        )


def viewer_target(args: argparse.Namespace) -> ViewerTarget:
    """The live Rerun viewers asked for; checks the display first (exit 2 without one)."""
    from teleop.recording.sinks import ViewerTarget

    spawn = bool(getattr(args, "spawn", False))
    if spawn:
        _need_display("--spawn")
    if getattr(args, "viewer", None) == "mujoco":
        _need_display("--viewer mujoco")
    return ViewerTarget(
        connect=getattr(args, "connect", None),
        spawn=spawn,
        serve=getattr(args, "serve", None),
        on_serve=_print_served,
    )


def _print_served(url: str) -> None:
    # stderr: stdout may carry --json -
    print(f"serving the session to a browser: open {url}", file=sys.stderr, flush=True)


def recorder_for(args: argparse.Namespace, rrd: Path | str | None) -> Recorder:
    """A :class:`~teleop.recording.Recorder` for ``--rrd`` and the live viewers (with the cell
    blueprint); a disabled one when none is asked for (``recorder.enabled`` is then false)."""
    from teleop.recording import Recorder

    return Recorder(rrd, viewer=viewer_target(args))


def prepare_offscreen(args: argparse.Namespace) -> None:
    """With ``--video`` (or a dataset camera) and no display, choose OSMesa for MuJoCo's
    offscreen rendering.

    Call it before mujoco is first imported: MuJoCo reads ``MUJOCO_GL`` once, at import.
    """
    wants = any(getattr(args, k, None) is not None for k in ("video", "dataset_camera", "camera"))
    if wants and "MUJOCO_GL" not in os.environ:
        if not has_display():
            os.environ["MUJOCO_GL"] = "osmesa"


def open_video(args: argparse.Namespace, model: Any) -> CellVideo | None:
    """The ``--video`` writer for ``model``'s camera, or ``None`` without ``--video``.

    Raises:
        UsageError: a bad path or the ``video`` extra missing (its message names the extra).
    """
    path = getattr(args, "video", None)
    if path is None:
        return None
    from teleop.sim.render import RenderError
    from teleop.sim.video import CellVideo

    try:
        return CellVideo(model, path)
    except RenderError as exc:
        raise UsageError(f"--video {path}: {exc}") from None


def use_model_camera(handle: Any, model: Any, name: str | None = None) -> bool:
    """Point a MuJoCo viewer handle's camera through the model's camera ``name`` (default
    :data:`teleop.sim.render.DEFAULT_CAMERA`, ``overview``), as a fixed camera.

    Args:
        handle: a viewer handle with a ``cam`` (``mujoco.MjvCamera``) and ``lock()``, as
            ``mujoco.viewer.launch_passive`` returns.
        model: the ``MjModel`` the viewer shows.

    Returns:
        whether the model has that camera (without it the viewer's free camera is kept).
    """
    import mujoco

    from teleop.sim.render import DEFAULT_CAMERA

    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name or DEFAULT_CAMERA)
    if cam_id < 0:
        return False
    with handle.lock():  # the viewer's thread reads the camera while it renders
        handle.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        handle.cam.fixedcamid = cam_id
    return True


class MujocoWindow:
    """MuJoCo's passive viewer on a model and its data, synced after each control tick and paced
    so simulated time runs no faster than the wall clock.

    Raises:
        UsageError: no display.
    """

    def __init__(self, model: Any, data: Any) -> None:
        _need_display("--viewer mujoco")
        import mujoco.viewer

        self._handle = mujoco.viewer.launch_passive(model, data)
        use_model_camera(self._handle, model)
        self._wall0 = time.perf_counter()

    @property
    def running(self) -> bool:
        return self._handle is not None and bool(self._handle.is_running())

    def sync(self, t_s: float) -> None:
        """Show the state at simulated time ``t_s`` [s], waiting until the wall clock reaches it."""
        if not self.running:
            return
        ahead = t_s - (time.perf_counter() - self._wall0)
        if ahead > 0:
            time.sleep(ahead)
        self._handle.sync()

    def close(self) -> None:
        handle, self._handle = self._handle, None
        if handle is not None:
            handle.close()


class Extras:
    """``--video`` and ``--viewer mujoco`` on one cell: opened together, fed after every control
    tick (:meth:`after_tick`), closed together (a video left by an exception is discarded).

    Args:
        args: the parsed options (``video``, ``viewer``; either may be absent).
        cell: the :class:`~teleop.sim.cell.Cell` (its ``model``, ``data`` and ``time_s``).

    Raises:
        UsageError: no display for the viewer, a bad video path, or the video extra missing.
    """

    def __init__(self, args: argparse.Namespace, cell: Any) -> None:
        self.cell = cell
        self.video = open_video(args, cell.model)
        self.window: MujocoWindow | None = None
        try:
            if getattr(args, "viewer", None) == "mujoco":
                self.window = MujocoWindow(cell.model, cell.data)
        except BaseException:
            if self.video is not None:
                self.video.close(discard=True)
            raise

    @property
    def active(self) -> bool:
        """Whether there is anything to feed (a video or a viewer)."""
        return self.video is not None or self.window is not None

    def after_tick(self) -> None:
        """Render the video frames due and sync the viewer, at the cell's simulated time."""
        t = self.cell.time_s
        if self.video is not None:
            self.video.capture(t, self.cell.data)
        if self.window is not None:
            self.window.sync(t)

    def close(self, *, discard: bool = False) -> None:
        try:
            if self.video is not None:
                self.video.close(discard=discard)
        finally:
            if self.window is not None:
                self.window.close()

    def __enter__(self) -> Extras:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *rest: object) -> None:
        self.close(discard=exc_type is not None)
