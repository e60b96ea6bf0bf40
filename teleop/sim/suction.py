"""The suction gripper: which box is under the cup, and the weld that holds it.

Vacuum on welds a box to the tool only if the cup touches it, or is within ``max_gap_m`` of its face
and roughly aligned with it (the cup axis within ``max_tilt_rad`` of the face normal, the cup centre
over the face). Each box has its own weld equality ``suction_<box>`` in ``models/cell.xml``,
inactive at start.
Before a weld is switched on, the current pose of the box relative to the tool is written into
``model.eq_data`` (MuJoCo would otherwise pull the box to the relative pose of the compiled model),
so the box does not move when it is gripped.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from teleop.errors import TeleopError

__all__ = ["BoxHandle", "Suction", "SuctionConfig", "SuctionResult", "relative_pose"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SuctionConfig:
    """When the cup may grip a box.

    Attributes:
        max_gap_m: largest distance between the cup and the box face that still grips (0: contact
            only).
        max_tilt_rad: largest angle between the cup axis and the box face normal.
    """

    max_gap_m: float = 0.004
    max_tilt_rad: float = math.radians(15.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_gap_m) and 0.0 <= self.max_gap_m <= 0.05):
            raise TeleopError(
                f"SuctionConfig.max_gap_m: expected 0..0.05 m, got {self.max_gap_m!r}"
            )
        if not (math.isfinite(self.max_tilt_rad) and 0.0 < self.max_tilt_rad <= math.pi / 2):
            raise TeleopError(
                f"SuctionConfig.max_tilt_rad: expected (0, pi/2] rad, got {self.max_tilt_rad!r}"
            )


@dataclass(frozen=True)
class SuctionResult:
    """The outcome of vacuum on: ``ok``, the box gripped (or None) and why, for status and log."""

    ok: bool
    box: str | None
    reason: str

    def __bool__(self) -> bool:
        return self.ok


@dataclass(frozen=True)
class BoxHandle:
    """Ids of one grippable box: its body, its (single, box-shaped) geom and its suction weld."""

    name: str
    body_id: int
    geom_id: int
    eq_id: int


def relative_pose(data: mujoco.MjData, body1: int, body2: int) -> tuple[np.ndarray, np.ndarray]:
    """Pose of ``body2`` in ``body1``'s frame: position [m] and quaternion (wxyz), a weld's
    ``relpose``."""
    r1 = data.xmat[body1].reshape(3, 3)
    pos = r1.T @ (data.xpos[body2] - data.xpos[body1])
    q1_inv = np.empty(4)
    mujoco.mju_negQuat(q1_inv, data.xquat[body1])
    quat = np.empty(4)
    mujoco.mju_mulQuat(quat, q1_inv, data.xquat[body2])
    mujoco.mju_normalize4(quat)
    return pos, quat


class Suction:
    """Grip and release boxes with the weld equalities of a compiled cell.

    Args:
        model, data: the cell.
        tool_body: body id of the tool (body1 of every weld).
        cup_geom: geom id of the suction cup.
        tcp_site: site id of the TCP at the cup face (its z axis points out of the tool).
        boxes: the grippable boxes by name.
        config: the grip test.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        *,
        tool_body: int,
        cup_geom: int,
        tcp_site: int,
        boxes: Mapping[str, BoxHandle],
        config: SuctionConfig | None = None,
    ) -> None:
        self.model = model
        self.data = data
        self.tool_body = tool_body
        self.cup_geom = cup_geom
        self.tcp_site = tcp_site
        self.boxes = dict(boxes)
        self.config = config or SuctionConfig()
        for b in self.boxes.values():
            if model.geom_type[b.geom_id] != mujoco.mjtGeom.mjGEOM_BOX:
                raise TeleopError(f"suction: box {b.name!r}: geom {b.geom_id} is not a box geom")
            if model.eq_type[b.eq_id] != mujoco.mjtEq.mjEQ_WELD:
                raise TeleopError(f"suction: box {b.name!r}: equality {b.eq_id} is not a weld")
            if model.eq_obj1id[b.eq_id] != tool_body or model.eq_obj2id[b.eq_id] != b.body_id:
                raise TeleopError(
                    f"suction: weld of box {b.name!r} must join the tool (body1) and the box "
                    "(body2)"
                )

    def attached(self) -> str | None:
        """The box held by the vacuum, or None."""
        for b in self.boxes.values():
            if self.data.eq_active[b.eq_id]:
                return b.name
        return None

    def _assess(self, b: BoxHandle) -> tuple[float, str | None]:
        """Gap [m] between cup and box, and why the box cannot be gripped (None when it can)."""
        cfg = self.config
        gap = mujoco.mj_geomDistance(self.model, self.data, self.cup_geom, b.geom_id, 0.05, None)
        if gap > cfg.max_gap_m:
            return (
                gap,
                f"{b.name} is {gap * 1000:.1f} mm from the cup "
                f"(grips within {cfg.max_gap_m * 1000:.1f} mm)",
            )
        tool_axis = self.data.site_xmat[self.tcp_site].reshape(3, 3)[:, 2]
        r = self.data.geom_xmat[b.geom_id].reshape(3, 3)
        dots = r.T @ tool_axis
        k = int(np.argmax(np.abs(dots)))
        # the face normal pointing out of the box towards the cup is opposite to the tool axis
        tilt = math.acos(min(1.0, abs(float(dots[k]))))
        if tilt > cfg.max_tilt_rad:
            return (
                gap,
                f"{b.name}: cup axis {math.degrees(tilt):.1f} deg off the face normal "
                f"(max {math.degrees(cfg.max_tilt_rad):.0f})",
            )
        local = r.T @ (self.data.site_xpos[self.tcp_site] - self.data.geom_xpos[b.geom_id])
        half = self.model.geom_size[b.geom_id]
        if np.sign(local[k]) != -np.sign(dots[k]):
            return gap, f"{b.name}: the cup is not on the face it points at"
        others = [j for j in range(3) if j != k]
        if any(abs(local[j]) > half[j] for j in others):
            return gap, f"{b.name}: the cup centre is not over the box face"
        return gap, None

    def candidate(self) -> tuple[str | None, str]:
        """The box that vacuum on would grip now, and a reason (why not, or what)."""
        best: tuple[float, str] | None = None
        reasons = []
        for b in self.boxes.values():
            gap, why = self._assess(b)
            if why is None:
                if best is None or gap < best[0]:
                    best = (gap, b.name)
            else:
                reasons.append((gap, why))
        if best is not None:
            return best[1], f"{best[1]} under the cup (gap {max(best[0], 0.0) * 1000:.1f} mm)"
        if not reasons:
            return None, "no boxes in the cell"
        reasons.sort()
        return None, f"nothing to grip: {reasons[0][1]}"

    def activate(self) -> SuctionResult:
        """Vacuum on: weld the box under the cup, keeping its current pose relative to the tool."""
        held = self.attached()
        if held is not None:
            return SuctionResult(True, held, f"already holding {held}")
        name, reason = self.candidate()
        if name is None:
            log.info("vacuum on: %s", reason)
            return SuctionResult(False, None, reason)
        b = self.boxes[name]
        pos, quat = relative_pose(self.data, self.tool_body, b.body_id)
        eq = self.model.eq_data[b.eq_id]
        eq[0:3] = 0.0  # anchor at body2's origin
        eq[3:6] = pos
        eq[6:10] = quat
        self.data.eq_active[b.eq_id] = 1
        log.info("vacuum on: gripped %s", name)
        return SuctionResult(True, name, reason)

    def release(self) -> str | None:
        """Vacuum off: release the held box (it falls); its name, or None when nothing was held."""
        held = self.attached()
        for b in self.boxes.values():
            self.data.eq_active[b.eq_id] = 0
        if held:
            log.info("vacuum off: released %s", held)
        return held
