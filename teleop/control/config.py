"""The jogging controller's settings: :class:`JogMode` and :class:`JogConfig` (limits, safety)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from teleop.errors import TeleopError

__all__ = ["MAX_JOG_SPEED_MPS", "JogConfig", "JogMode"]

MAX_JOG_SPEED_MPS = 0.25
"""ISO 10218-1 reduced speed for manual (jogging) mode: the TCP never exceeds it."""


class JogMode(enum.Enum):
    """How a jog command keeps the arm moving."""

    HOLD = "hold"
    """Hold-to-jog: motion only while the command keeps arriving; a smooth halt after
    ``hold_timeout_s``."""
    LATCHED = "latched"
    """The paper's reading: motion continues until STOP or another command."""


def _vec3(v, name: str) -> tuple[float, float, float]:
    t = tuple(float(x) for x in v)
    if len(t) != 3 or not all(math.isfinite(x) for x in t):
        raise TeleopError(f"JogConfig.{name}: expected 3 finite numbers [m], got {v!r}")
    return (t[0], t[1], t[2])


@dataclass(frozen=True)
class JogConfig:
    """Jogging speeds, limits and safety thresholds (SI units).

    Attributes:
        mode: hold-to-jog (default) or latched.
        linear_speed_mps: TCP jog speed, at most :data:`MAX_JOG_SPEED_MPS`; the measured TCP speed
            never exceeds it.
        speed_headroom_mps: jogs, RETURN_TO_POSE and LOOP command at most ``linear_speed_mps``
            less this (at most half the speed): the position servos lag the commanded velocity
            while it ramps and overshoot when the ramp ends, by up to 0.55 mm/s at 0.2 m/s² (a
            90 deg change of jog direction at 0.10 m/s measured 0.10004 m/s with a 0.5 mm/s
            headroom).
        linear_accel_mps2: TCP acceleration (and braking) limit. A command that lasts one glove
            sample accelerates for at most three ticks (30 ms), keeps that speed until the hold
            timeout and brakes: 0.2 m/s² moves the TCP by at most 0.7 mm, under the 1 mm the issue
            asks for.
        angular_accel_rps2: rotation acceleration limit (one glove sample: about 2 mrad, which moves
            a point 5 cm from the TCP by 0.1 mm).
        hold_fresh_s: in hold mode a motion speeds up only while its command is fresh (arrived
            within this before the tick starts: one glove period plus margin); a stale command
            keeps its speed.
        hold_timeout_s: in hold mode, halt smoothly when no command arrived for longer than this.
        conflict_window_s: two changes of motion command within this stop the motion (status
            CONFLICT) until no change has come for this long (:mod:`teleop.control.arbitration`).
        fence_lower_m, fence_upper_m: the workspace fence box of the TCP, world frame.
        singularity_decelerate_cond: Jacobian condition number above which motion towards a
            singularity slows down (11.4 at home; 30 is J5 at about 11 deg).
        singularity_halt_cond: ... and halts (80 is J5 at about 4 deg).
        joint_margin_rad: motion halts this far before a joint limit.
        joint_speed_fraction: fraction of the IRB 140's maximum joint speeds the IK may use.
        joint_brake_accel_rps2: a joint moving towards its limit slows so that it could stop at this
            deceleration before the margin.
        collision_slowdown_distance_m: arm-table/floor distance below which approaching motion
            slows down.
        collision_stop_distance_m: ... and at which it stops.
        ik_damping: Levenberg-Marquardt damping of the IK.
        damping_task_cost: cost of the joint-velocity damping task.
        tracking_tolerance_m, tracking_tolerance_rad: a tick whose IK solution misses the target by
            more halts (the target is pulled back to the reached pose).
        goal_tolerance_m, goal_tolerance_rad: a saved pose counts as reached within these.
    """

    mode: JogMode = JogMode.HOLD
    linear_speed_mps: float = 0.10
    speed_headroom_mps: float = 0.001
    angular_speed_rps: float = 0.5
    linear_accel_mps2: float = 0.2
    angular_accel_rps2: float = 1.0
    hold_fresh_s: float = 0.02
    hold_timeout_s: float = 0.1
    conflict_window_s: float = 0.1
    fence_lower_m: tuple[float, float, float] = (0.30, -0.45, 0.27)
    fence_upper_m: tuple[float, float, float] = (0.80, 0.45, 0.80)
    singularity_decelerate_cond: float = 30.0
    singularity_halt_cond: float = 80.0
    joint_margin_rad: float = math.radians(2.0)
    joint_speed_fraction: float = 0.25
    joint_brake_accel_rps2: float = 1.0
    collision_slowdown_distance_m: float = 0.05
    collision_stop_distance_m: float = 0.015
    ik_damping: float = 1e-6
    damping_task_cost: float = 1e-4
    tracking_tolerance_m: float = 5e-4
    tracking_tolerance_rad: float = 5e-3
    goal_tolerance_m: float = 1e-4
    goal_tolerance_rad: float = 1e-3

    def __post_init__(self) -> None:
        if isinstance(self.mode, str):
            try:
                object.__setattr__(self, "mode", JogMode(self.mode.lower()))
            except ValueError:
                raise TeleopError(
                    f"JogConfig.mode: expected 'hold' or 'latched', got {self.mode!r}"
                ) from None
        if not isinstance(self.mode, JogMode):
            raise TeleopError(f"JogConfig.mode: expected a JogMode, got {self.mode!r}")
        if not (
            math.isfinite(self.linear_speed_mps)
            and 0.0 < self.linear_speed_mps <= MAX_JOG_SPEED_MPS
        ):
            raise TeleopError(
                f"JogConfig.linear_speed_mps: expected 0 < speed <= {MAX_JOG_SPEED_MPS} m/s "
                f"(ISO 10218-1 reduced speed), got {self.linear_speed_mps!r}"
            )
        h = self.speed_headroom_mps
        if isinstance(h, bool) or not isinstance(h, (int, float)) or not 0.0 <= h < math.inf:
            raise TeleopError(f"JogConfig.speed_headroom_mps: expected a number >= 0, got {h!r}")
        positive = (
            "angular_speed_rps",
            "linear_accel_mps2",
            "angular_accel_rps2",
            "hold_fresh_s",
            "hold_timeout_s",
            "conflict_window_s",
            "joint_margin_rad",
            "joint_brake_accel_rps2",
            "collision_slowdown_distance_m",
            "tracking_tolerance_m",
            "tracking_tolerance_rad",
            "goal_tolerance_m",
            "goal_tolerance_rad",
        )
        for name in positive:
            v = getattr(self, name)
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or not math.isfinite(v)
                or v <= 0
            ):
                raise TeleopError(f"JogConfig.{name}: expected a finite number > 0, got {v!r}")
        if self.angular_speed_rps > 2.0:
            raise TeleopError(
                "JogConfig.angular_speed_rps: expected at most 2 rad/s, "
                f"got {self.angular_speed_rps!r}"
            )
        if self.hold_fresh_s > self.hold_timeout_s:
            raise TeleopError(
                "JogConfig: expected hold_fresh_s <= hold_timeout_s, "
                f"got {self.hold_fresh_s!r} and {self.hold_timeout_s!r}"
            )
        if not 0.0 < self.joint_speed_fraction <= 1.0:
            raise TeleopError(
                "JogConfig.joint_speed_fraction: expected (0, 1], "
                f"got {self.joint_speed_fraction!r}"
            )
        if not 1.0 < self.singularity_decelerate_cond < self.singularity_halt_cond:
            raise TeleopError(
                "JogConfig: expected 1 < singularity_decelerate_cond < singularity_halt_cond, got "
                f"{self.singularity_decelerate_cond!r} and {self.singularity_halt_cond!r}"
            )
        if not 0.0 <= self.collision_stop_distance_m < self.collision_slowdown_distance_m:
            raise TeleopError(
                "JogConfig: expected 0 <= collision_stop_distance_m < "
                f"collision_slowdown_distance_m, got {self.collision_stop_distance_m!r} "
                f"and {self.collision_slowdown_distance_m!r}"
            )
        if self.ik_damping < 0 or self.damping_task_cost < 0:
            raise TeleopError("JogConfig: ik_damping and damping_task_cost must be >= 0")
        lo = _vec3(self.fence_lower_m, "fence_lower_m")
        hi = _vec3(self.fence_upper_m, "fence_upper_m")
        if not all(a < b for a, b in zip(lo, hi, strict=True)):
            raise TeleopError(
                "JogConfig: expected fence_lower_m < fence_upper_m on every axis, "
                f"got {lo} and {hi}"
            )
        object.__setattr__(self, "fence_lower_m", lo)
        object.__setattr__(self, "fence_upper_m", hi)
