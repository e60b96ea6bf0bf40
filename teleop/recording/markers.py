"""What the 3D view draws besides the model: the TCP's path and a frame around the held box.

The path is a line strip drawn in pieces of :data:`PIECE_S` seconds (``world/tcp_path/<k>``):
each flush re-logs the piece being drawn at the time of its newest point, so the viewer shows,
at any time, the path up to that time, and no piece grows beyond a few hundred points.

The held box is found from the model: a weld equality whose second body can move is a grip
(the cell's ``suction_<box>`` welds); while it is active, ``world/<box>/held`` draws a
wireframe box around the box's geoms, cleared on release, and ``teleop/attached`` logs the change.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import rerun as rr
from numpy.typing import NDArray

from teleop.recording.shapes import BodyLayout
from teleop.recording.timelines import SIM_TIME

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

__all__ = ["PIECE_S", "GripMarker", "TcpPath"]

PIECE_S = 10.0
"""Seconds of TCP path per line-strip entity."""
PATH_COLOR = (255, 140, 0, 255)
"""The TCP path: orange, visible on the grey floor and the brown table."""
PATH_RADIUS_M = 0.003
PATH_STEP_M = 0.002
"""A point joins the path only this far from the last one: a still arm adds nothing, and the strip
stays a few hundred points a piece."""
HELD_COLOR = (255, 230, 0, 255)
"""The frame around the held box: yellow."""
HELD_MARGIN_M = 0.006
"""How far the frame stands off the box's faces."""


class TcpPath:
    """The TCP positions logged so far, drawn as line-strip pieces on each flush."""

    def __init__(self) -> None:
        self._piece = -1
        self._points: list[NDArray[np.float64]] = []
        self._t = 0.0
        self._dirty = False

    def append(self, t: float, pos_m: NDArray[np.float64]) -> None:
        """The TCP at ``t`` [s] (already checked by the caller)."""
        self._t = t
        if self._points:
            last = self._points[-1]
            dx, dy, dz = pos_m[0] - last[0], pos_m[1] - last[1], pos_m[2] - last[2]
            if dx * dx + dy * dy + dz * dz < PATH_STEP_M * PATH_STEP_M:
                return
        self._points.append(pos_m)
        self._dirty = True
        if self._piece < 0:
            self._piece = int(t // PIECE_S)

    def flush(self, rec: rr.RecordingStream) -> None:
        """Log the piece being drawn (and start the next one when its time is up)."""
        if not self._dirty or len(self._points) < 2:
            return
        self._dirty = False
        rec.set_time(SIM_TIME, duration=self._t)
        rec.log(
            f"world/tcp_path/{self._piece}",
            rr.LineStrips3D(
                [np.asarray(self._points, dtype=np.float64)],
                radii=PATH_RADIUS_M,
                colors=[PATH_COLOR],
            ),
        )
        piece = int(self._t // PIECE_S)
        if piece != self._piece:
            # the next piece starts where this one ended, so the path has no gap
            self._piece = piece
            self._points = self._points[-1:]


class GripMarker:
    """Marks the box held by an active weld; logs only on a change."""

    def __init__(self) -> None:
        self._welds: list[tuple[int, str, str, list[NDArray[np.float64]]]] | None = None
        self._held: int | None = None

    def setup(self, model: mujoco.MjModel, layout: BodyLayout) -> None:
        """Find the grips of ``model``: welds whose second body can move, and that body's boxes."""
        import mujoco

        moving = set(layout.moving.tolist())
        welds = []
        for e in range(model.neq):
            body = int(model.eq_obj2id[e])
            if model.eq_type[e] != mujoco.mjtEq.mjEQ_WELD or body not in moving:
                continue
            geoms = [
                g
                for g in range(model.ngeom)
                if model.geom_bodyid[g] == body and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
            ]
            extents = [np.asarray(model.geom_pos[g]) for g in geoms]
            extents += [np.asarray(model.geom_size[g]) + HELD_MARGIN_M for g in geoms]
            name = model.body(body).name or f"body{body}"
            welds.append((e, layout.paths[body], name, extents))
        self._welds = welds

    @property
    def ready(self) -> bool:
        return self._welds is not None

    def update(self, rec: rr.RecordingStream, t: float, eq_active: NDArray[np.uint8]) -> None:
        """Compare the active welds with the last tick's; log the change at ``t`` [s]."""
        held = None
        for e, _, _, _ in self._welds or ():
            if eq_active[e]:
                held = e
                break
        if held == self._held:
            return
        rec.set_time(SIM_TIME, duration=t)
        for e, path, name, extents in self._welds or ():
            if e == self._held:
                rec.log(f"{path}/held", rr.Clear(recursive=False))
                rec.log("teleop/attached", rr.TextLog(f"released {name}", level="INFO"))
            if e == held:
                n = len(extents) // 2
                rec.log(
                    f"{path}/held",
                    rr.Boxes3D(
                        centers=extents[:n],
                        half_sizes=extents[n:],
                        colors=[HELD_COLOR],
                        radii=0.002,
                        fill_mode=rr.components.FillMode.MajorWireframe,
                        labels=["held"] * n,
                    ),
                )
                rec.log("teleop/attached", rr.TextLog(f"holding {name}", level="INFO"))
        self._held = held
