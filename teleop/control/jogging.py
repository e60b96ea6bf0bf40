"""Cartesian jogging of the arm with mink differential IK and MoveIt-Servo-style safety.

Every control tick (100 Hz) :meth:`JogController.step`:

1. turns the active motion into a desired TCP twist (a jog axis at jog speed; a straight line to a saved
   pose for RETURN_TO_POSE and LOOP; zero after STOP or, in hold-to-jog, a command timeout);
2. ramps the twist towards it under the acceleration limits, and brakes it in front of the workspace
   fence so the TCP stops on the fence;
3. integrates the target pose (translations along world axes; rotations about world axes through the TCP)
   and solves mink IK on the arm-only model (FrameTask on the TCP, a small DampingTask;
   ConfigurationLimit with a margin, VelocityLimit from the joint speeds, CollisionAvoidanceLimit of the
   arm against the table and floor; solver daqp);
4. scales the step down when it moves towards a singularity (Jacobian condition number between
   ``singularity_decelerate_cond`` and ``singularity_halt_cond``, a halt above) or towards the table
   (distance between ``collision_stop_distance_m`` and ``collision_slowdown_distance_m``);
5. halts — keeps the joints where they are and pulls the target back to the reached pose — whenever the IK
   cannot reach the target (a joint at its limit margin, the collision constraint, a singularity), so an
   infeasible target never turns into a jump.

The joint targets are the controller's own integrated joint angles (open-loop in joint space, as a robot
controller's interpolator), sent to the position servos of :class:`~teleop.sim.cell.Cell`.
"""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

import mink
import numpy as np
from numpy.typing import ArrayLike, NDArray

from teleop.commands.command import Command
from teleop.errors import TeleopError
from teleop.frames import matrix_to_quat
from teleop.sim.arm_model import TCP_SITE, ArmModel

__all__ = ["MAX_JOG_SPEED_MPS", "JogConfig", "JogController", "JogMode", "JogStatus", "Motion"]

log = logging.getLogger(__name__)

MAX_JOG_SPEED_MPS = 0.25
"""ISO 10218-1 reduced speed for manual (jogging) mode: the TCP never exceeds it."""


class JogMode(enum.Enum):
    """How a jog command keeps the arm moving."""

    HOLD = "hold"
    """Hold-to-jog: motion only while the command keeps arriving; a smooth halt after ``hold_timeout_s``."""
    LATCHED = "latched"
    """The paper's reading: motion continues until STOP or another command."""


class JogStatus(enum.Enum):
    """What the controller did this tick, most severe first in :data:`_SEVERITY`."""

    OK = "OK"
    DECELERATE_SINGULARITY = "DECELERATE_SINGULARITY"
    HALT_SINGULARITY = "HALT_SINGULARITY"
    JOINT_BOUND = "JOINT_BOUND"
    COLLISION = "COLLISION"
    FENCE = "FENCE"
    TIMEOUT = "TIMEOUT"
    NOTHING_TO_GRIP = "NOTHING_TO_GRIP"


_SEVERITY = (
    JogStatus.HALT_SINGULARITY,
    JogStatus.JOINT_BOUND,
    JogStatus.COLLISION,
    JogStatus.FENCE,
    JogStatus.DECELERATE_SINGULARITY,
    JogStatus.NOTHING_TO_GRIP,
    JogStatus.TIMEOUT,
)


_HALT_SCALE = 0.05
"""A singularity slowdown below this fraction of the jog speed halts instead (MoveIt Servo's hard stop)."""


class Motion(enum.Enum):
    """The controller's current motion."""

    IDLE = "idle"
    JOG = "jog"
    RETURN = "return"
    LOOP = "loop"


def _vec3(v, name: str) -> tuple[float, float, float]:
    t = tuple(float(x) for x in v)
    if len(t) != 3 or not all(math.isfinite(x) for x in t):
        raise TeleopError(f"JogConfig.{name}: expected 3 finite numbers [m], got {v!r}")
    return t  # type: ignore[return-value]


@dataclass(frozen=True)
class JogConfig:
    """Jogging speeds, limits and safety thresholds (SI units).

    Attributes:
        mode: hold-to-jog (default) or latched.
        linear_speed_mps: TCP jog speed, at most :data:`MAX_JOG_SPEED_MPS`.
        angular_speed_rps: tool rotation speed about the TCP.
        linear_accel_mps2: TCP acceleration (and braking) limit. A command that lasts one glove sample
            accelerates for at most three ticks (30 ms), keeps that speed until the hold timeout and
            brakes: 0.2 m/s² moves the TCP by at most 0.7 mm, under the 1 mm the issue asks for.
        angular_accel_rps2: rotation acceleration limit (one glove sample: about 2 mrad, which moves a
            point 5 cm from the TCP by 0.1 mm).
        hold_fresh_s: in hold mode a motion speeds up only while its command is fresh (arrived within
            this before the tick starts: one glove period plus margin); a stale command keeps its speed.
        hold_timeout_s: in hold mode, halt smoothly when no command arrived for longer than this.
        fence_lower_m, fence_upper_m: the workspace fence box of the TCP, world frame.
        singularity_decelerate_cond: Jacobian condition number above which motion towards a singularity
            slows down (11.4 at home; 30 is J5 at about 11 deg).
        singularity_halt_cond: ... and halts (80 is J5 at about 4 deg).
        joint_margin_rad: motion halts this far before a joint limit.
        joint_speed_fraction: fraction of the IRB 140's maximum joint speeds the IK may use.
        joint_brake_accel_rps2: a joint moving towards its limit slows so that it could stop at this
            deceleration before the margin.
        collision_slowdown_distance_m: arm-table/floor distance below which approaching motion slows down.
        collision_stop_distance_m: ... and at which it stops.
        ik_damping: Levenberg-Marquardt damping of the IK.
        damping_task_cost: cost of the joint-velocity damping task.
        tracking_tolerance_m, tracking_tolerance_rad: a tick whose IK solution misses the target by more
            halts (the target is pulled back to the reached pose).
        goal_tolerance_m, goal_tolerance_rad: a saved pose counts as reached within these.
    """

    mode: JogMode = JogMode.HOLD
    linear_speed_mps: float = 0.10
    angular_speed_rps: float = 0.5
    linear_accel_mps2: float = 0.2
    angular_accel_rps2: float = 1.0
    hold_fresh_s: float = 0.02
    hold_timeout_s: float = 0.1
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
        positive = (
            "angular_speed_rps",
            "linear_accel_mps2",
            "angular_accel_rps2",
            "hold_fresh_s",
            "hold_timeout_s",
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
                f"JogConfig.angular_speed_rps: expected at most 2 rad/s, got {self.angular_speed_rps!r}"
            )
        if self.hold_fresh_s > self.hold_timeout_s:
            raise TeleopError(
                f"JogConfig: expected hold_fresh_s <= hold_timeout_s, got {self.hold_fresh_s!r} and {self.hold_timeout_s!r}"
            )
        if not 0.0 < self.joint_speed_fraction <= 1.0:
            raise TeleopError(
                f"JogConfig.joint_speed_fraction: expected (0, 1], got {self.joint_speed_fraction!r}"
            )
        if not 1.0 < self.singularity_decelerate_cond < self.singularity_halt_cond:
            raise TeleopError(
                "JogConfig: expected 1 < singularity_decelerate_cond < singularity_halt_cond, got "
                f"{self.singularity_decelerate_cond!r} and {self.singularity_halt_cond!r}"
            )
        if not 0.0 <= self.collision_stop_distance_m < self.collision_slowdown_distance_m:
            raise TeleopError(
                "JogConfig: expected 0 <= collision_stop_distance_m < collision_slowdown_distance_m, got "
                f"{self.collision_stop_distance_m!r} and {self.collision_slowdown_distance_m!r}"
            )
        if self.ik_damping < 0 or self.damping_task_cost < 0:
            raise TeleopError("JogConfig: ik_damping and damping_task_cost must be >= 0")
        lo = _vec3(self.fence_lower_m, "fence_lower_m")
        hi = _vec3(self.fence_upper_m, "fence_upper_m")
        if not all(a < b for a, b in zip(lo, hi, strict=True)):
            raise TeleopError(
                f"JogConfig: expected fence_lower_m < fence_upper_m on every axis, got {lo} and {hi}"
            )
        object.__setattr__(self, "fence_lower_m", lo)
        object.__setattr__(self, "fence_upper_m", hi)


def _ramp(current: NDArray, desired: NDArray, max_change: float) -> NDArray:
    """``current`` moved towards ``desired`` by at most ``max_change`` (Euclidean norm)."""
    d = desired - current
    n = float(np.linalg.norm(d))
    if n <= max_change:
        return desired.copy()
    return current + d * (max_change / n)


def _cap_norm(x: NDArray, limit: float) -> NDArray:
    n = float(np.linalg.norm(x))
    return x if n <= limit else x * (limit / n)


def _rotvec_matrix(w: NDArray) -> NDArray:
    """Rotation matrix of the rotation vector ``w`` (Rodrigues)."""
    theta = float(np.linalg.norm(w))
    if theta < 1e-12:
        return np.eye(3)
    k = w / theta
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * kx + (1.0 - math.cos(theta)) * (kx @ kx)


def _matrix_rotvec(r: NDArray) -> NDArray:
    """Rotation vector of the rotation matrix ``r`` (angle in [0, pi])."""
    cos = max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0))
    axis = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    s = float(np.linalg.norm(axis)) / 2.0
    theta = math.atan2(s, cos)
    if theta < 1e-9:
        return axis / 2.0
    if math.pi - theta < 1e-6:  # near pi: axis from the symmetric part
        m = (r + np.eye(3)) / 2.0
        k = int(np.argmax(np.diag(m)))
        v = m[:, k] / math.sqrt(max(m[k, k], 1e-12))
        return v * theta
    return axis * (theta / (2.0 * s))


class JogController:
    """Commands in, joint position targets out, one control tick at a time.

    Args:
        cell: the simulated cell; its arm's measured joint angles are the start, and VACUUM_ON/OFF go to
            its suction. (Any object with ``arm_q()``, ``suction_on()`` and ``suction_off()`` will do.)
        config: speeds, limits and thresholds.
        arm: the arm-only IK model (default: ``models/arm_scene.xml``).
        t0_s: the controller's clock at the start; :meth:`command` times are on the same clock, which
            :meth:`step` advances by its ``dt_s``.
    """

    def __init__(
        self,
        cell,
        config: JogConfig | None = None,
        *,
        arm: ArmModel | None = None,
        t0_s: float = 0.0,
    ) -> None:
        self.cell = cell
        self.config = config or JogConfig()
        self.arm = arm or ArmModel()
        cfg = self.config
        model = self.arm.model
        self.configuration = mink.Configuration(model)
        self.frame_task = mink.FrameTask(
            TCP_SITE, "site", position_cost=1.0, orientation_cost=1.0, lm_damping=0.0
        )
        self.damping_task = mink.DampingTask(model, cost=cfg.damping_task_cost)
        self.tasks = [self.frame_task, self.damping_task]
        self._joint_speed_limit = self.arm.max_speed_rps * cfg.joint_speed_fraction
        speeds = {
            n: float(s) * cfg.joint_speed_fraction
            for n, s in zip(self.arm.joint_names, self.arm.max_speed_rps, strict=True)
        }
        self.collision_limit = mink.CollisionAvoidanceLimit(
            model,
            geom_pairs=[(list(self.arm.arm_geom_ids), list(self.arm.obstacle_geom_ids))],
            # a backstop inside the slowdown zone: the slowdown stops the arm first, so the QP constraint
            # never bends the path
            minimum_distance_from_collisions=cfg.collision_stop_distance_m / 2.0,
            collision_detection_distance=cfg.collision_stop_distance_m,
        )
        self.limits = [
            mink.ConfigurationLimit(
                model, gain=0.95, min_distance_from_limits=cfg.joint_margin_rad
            ),
            mink.VelocityLimit(model, speeds),
            self.collision_limit,
        ]
        self._fence_lo = np.array(cfg.fence_lower_m)
        self._fence_hi = np.array(cfg.fence_upper_m)
        self.reset(np.asarray(cell.arm_q(), dtype=np.float64), t0_s=t0_s)

    # -- state -------------------------------------------------------------------------------------------
    def reset(self, q: ArrayLike, *, t0_s: float = 0.0) -> None:
        """Start over at joint angles ``q``: no motion, no saved poses."""
        q = np.asarray(q, dtype=np.float64).copy()
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise TeleopError(f"JogController.reset: expected 6 finite joint angles, got {q!r}")
        self.q = q
        self.t = float(t0_s)
        self.motion = Motion.IDLE
        self.jog_command: Command | None = None
        self.saved_poses: list[tuple[NDArray, NDArray]] = []
        self.loop_index = 0
        self.v = np.zeros(3)
        self.w = np.zeros(3)
        self.p_target, self.r_target = self.arm.fk(self.q)
        self._last_arrival_s = -math.inf
        self._last_seen_s = -math.inf
        self._last_command: Command | None = None
        self._pending: set[JogStatus] = set()
        self._timed_out = False
        self.status = JogStatus.OK
        self.flags: frozenset[JogStatus] = frozenset()
        self.last_suction = None
        self.cond = self.arm.condition_number(self.q)

    @property
    def moving(self) -> bool:
        """Whether the target twist is non-zero."""
        return bool(np.any(self.v) or np.any(self.w))

    def target_pose(self) -> tuple[NDArray, NDArray]:
        """The integrated TCP target: position [m] and quaternion (wxyz)."""
        return self.p_target.copy(), matrix_to_quat(self.r_target)

    def commanded_tcp_pose(self) -> tuple[NDArray, NDArray]:
        """The TCP pose of the commanded joint angles: position [m] and quaternion (wxyz)."""
        p, r = self.arm.fk(self.q)
        return p, matrix_to_quat(r)

    # -- commands ----------------------------------------------------------------------------------------
    def command(self, cmd: Command, t_s: float) -> None:
        """A command arrives at time ``t_s`` (the controller's clock).

        Repeats of a one-shot command (SAVE_POSE, VACUUM_ON, VACUUM_OFF) while it keeps arriving fire only
        once: a gesture held for a second arrives ~66 times.
        """
        if not isinstance(cmd, Command):
            raise TeleopError(f"JogController.command: expected a Command, got {cmd!r}")
        if cmd is Command.NONE:
            return  # nothing spotted: not an arrival (hold-to-jog times out), latched motion continues
        t_s = float(t_s)
        repeat = cmd is self._last_command and t_s - self._last_seen_s <= self.config.hold_timeout_s
        self._last_command = cmd
        self._last_seen_s = t_s
        if not cmd.is_one_shot:
            # only motion commands keep a hold-to-jog motion alive
            self._last_arrival_s = t_s
            self._timed_out = False
        if cmd is Command.STOP:
            self.motion = Motion.IDLE
            self.jog_command = None
        elif cmd.is_jog:
            self.motion = Motion.JOG
            self.jog_command = cmd
        elif cmd is Command.RETURN_TO_POSE or cmd is Command.LOOP:
            if not self.saved_poses:
                if not repeat:
                    log.warning("%s: no saved pose yet (use SAVE_POSE first)", cmd.label)
                self.motion = Motion.IDLE
                return
            want = Motion.RETURN if cmd is Command.RETURN_TO_POSE else Motion.LOOP
            if self.motion is not want:
                self.motion = want
                self.loop_index = len(self.saved_poses) - 1 if want is Motion.RETURN else 0
            self.jog_command = None
        elif repeat:
            return
        elif cmd is Command.SAVE_POSE:
            self.saved_poses.append((self.p_target.copy(), self.r_target.copy()))
            log.info(
                "saved pose %d at %s", len(self.saved_poses), np.round(self.p_target, 4).tolist()
            )
        elif cmd is Command.VACUUM_ON:
            self.last_suction = self.cell.suction_on()
            if not self.last_suction:
                self._pending.add(JogStatus.NOTHING_TO_GRIP)
        elif cmd is Command.VACUUM_OFF:
            self.cell.suction_off()
            self.last_suction = None

    # -- the control tick --------------------------------------------------------------------------------
    def _desired_twist(self, flags: set[JogStatus]) -> tuple[NDArray, NDArray]:
        cfg = self.config
        zero = np.zeros(3)
        if self.motion is Motion.IDLE:
            return zero, zero
        if cfg.mode is JogMode.HOLD and self.t - self._last_arrival_s > cfg.hold_timeout_s:
            if not self._timed_out:
                log.info(
                    "hold-to-jog: no command for %.3f s, halting", self.t - self._last_arrival_s
                )
            self._timed_out = True
            self.motion = Motion.IDLE
            self.jog_command = None
            return zero, zero
        if self.motion is Motion.JOG:
            c = self.jog_command
            axis = np.zeros(3)
            axis[c.axis] = c.sign
            if c.is_translation:
                return axis * cfg.linear_speed_mps, zero
            return zero, axis * cfg.angular_speed_rps
        # RETURN / LOOP: straight line (position) and a fixed-axis rotation to the goal, at jog speed
        p_goal, r_goal = self.saved_poses[self.loop_index]
        e_p = p_goal - self.p_target
        e_r = _matrix_rotvec(r_goal @ self.r_target.T)
        dp, dr = float(np.linalg.norm(e_p)), float(np.linalg.norm(e_r))
        if dp < cfg.goal_tolerance_m and dr < cfg.goal_tolerance_rad:
            self.p_target, self.r_target = p_goal.copy(), r_goal.copy()
            if self.motion is Motion.RETURN:
                self.motion = Motion.IDLE
            else:
                self.loop_index = (self.loop_index + 1) % len(self.saved_poses)
            return zero, zero
        # the largest k such that k * e stays within speed and within braking distance, on both parts
        k = math.inf
        if dp > 0:
            k = min(k, cfg.linear_speed_mps / dp, math.sqrt(2.0 * cfg.linear_accel_mps2 / dp))
        if dr > 0:
            k = min(k, cfg.angular_speed_rps / dr, math.sqrt(2.0 * cfg.angular_accel_rps2 / dr))
        return e_p * k, e_r * k

    def _fence_brake(self, v: NDArray, flags: set[JogStatus]) -> NDArray:
        """Limit each velocity component so the TCP can stop on the fence (v <= sqrt(2 a d))."""
        a = self.config.linear_accel_mps2
        out = v.copy()
        for i in range(3):
            if out[i] > 0:
                vmax = math.sqrt(2.0 * a * max(0.0, self._fence_hi[i] - self.p_target[i]))
                if out[i] > vmax:
                    out[i] = vmax
                    flags.add(JogStatus.FENCE)
            elif out[i] < 0:
                vmax = math.sqrt(2.0 * a * max(0.0, self.p_target[i] - self._fence_lo[i]))
                if -out[i] > vmax:
                    out[i] = -vmax
                    flags.add(JogStatus.FENCE)
        return out

    def _fence_clip(self, p: NDArray) -> NDArray:
        """Keep a target inside the fence; a target already outside (a fence that excludes the start) may
        only move back in, never jump onto the fence."""
        lo = np.minimum(self._fence_lo, self.p_target)
        hi = np.maximum(self._fence_hi, self.p_target)
        return np.clip(p, lo, hi)

    def _solve(self, p: NDArray, r: NDArray, dt_s: float) -> NDArray | None:
        """Joint velocity [rad/s] that takes the TCP towards pose (p, r), or None when the QP fails."""
        self.configuration.update(self.q)
        self.frame_task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r), p)
        )
        try:
            return mink.solve_ik(
                self.configuration,
                self.tasks,
                dt_s,
                solver="daqp",
                damping=self.config.ik_damping,
                limits=self.limits,
            )
        except mink.NoSolutionFound:
            return None

    def _halt(self, flags: set[JogStatus], why: JogStatus) -> None:
        """Stay where we are: the target becomes the reached pose (no wind-up, no jump later)."""
        flags.add(why)
        self.p_target, self.r_target = self.arm.fk(self.q)
        self.v = np.zeros(3)
        self.w = np.zeros(3)

    def step(self, dt_s: float) -> NDArray[np.float64]:
        """One control tick of ``dt_s`` seconds; the joint position targets [rad] for the servos."""
        if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and 0.0 < dt_s <= 0.1):
            raise TeleopError(f"JogController.step: expected 0 < dt_s <= 0.1 s, got {dt_s!r}")
        cfg = self.config
        self.t += dt_s
        flags: set[JogStatus] = set(self._pending)
        self._pending.clear()

        v_des, w_des = self._desired_twist(flags)
        if cfg.mode is JogMode.HOLD and self.t - dt_s - self._last_arrival_s > cfg.hold_fresh_s:
            # a stale command (between one glove period and the timeout) may not speed the motion up
            v_des = _cap_norm(v_des, float(np.linalg.norm(self.v)))
            w_des = _cap_norm(w_des, float(np.linalg.norm(self.w)))
        self.v = _ramp(self.v, v_des, cfg.linear_accel_mps2 * dt_s)
        self.w = _ramp(self.w, w_des, cfg.angular_accel_rps2 * dt_s)
        self.v = self._fence_brake(self.v, flags)
        if self._timed_out and self.moving:
            flags.add(JogStatus.TIMEOUT)
        if not self.moving:
            self._finish(flags)
            return self.q.copy()

        # near a singularity the joint speeds a twist needs grow without bound: scale the twist so that no
        # joint needs more than 90 % of its speed limit, so that the QP's VelocityLimit never bends the path
        qd_free = np.linalg.lstsq(
            self.arm.jacobian(self.q), np.concatenate([self.v, self.w]), rcond=None
        )[0]
        need = np.abs(qd_free) / (0.9 * self._joint_speed_limit)
        pre = 1.0 / float(need.max()) if need.max() > 1.0 else 1.0
        if pre < 1.0:
            flags.add(JogStatus.DECELERATE_SINGULARITY)
        p_new = self._fence_clip(self.p_target + self.v * (pre * dt_s))
        r_new = _rotvec_matrix(self.w * (pre * dt_s)) @ self.r_target
        qd = self._solve(p_new, r_new, dt_s)
        if qd is None:
            log.warning("IK: no solution at t = %.3f s; halting", self.t)
            near = self._near_joint_limit(self.q)
            self._halt(flags, JogStatus.JOINT_BOUND if near else JogStatus.COLLISION)
            self._finish(flags)
            return self.q.copy()
        q_new = self.q + qd * dt_s

        # safety scaling (MoveIt Servo): towards a joint limit, a singularity, the table
        step_q = qd * dt_s
        scale = self._joint_brake_scale(qd, flags)
        cond_new = self.arm.condition_number(q_new)
        if cond_new > cfg.singularity_decelerate_cond and cond_new > self.cond:
            s = (cfg.singularity_halt_cond - cond_new) / (
                cfg.singularity_halt_cond - cfg.singularity_decelerate_cond
            )
            if (
                s <= _HALT_SCALE
            ):  # the slowdown has all but stopped the arm: call it a halt, and hold
                flags.add(JogStatus.HALT_SINGULARITY)
                s = 0.0
            else:
                flags.add(JogStatus.DECELERATE_SINGULARITY)
            scale = min(scale, s)
        d_slow = cfg.collision_slowdown_distance_m
        d_new = self.arm.min_obstacle_distance(q_new, d_slow)
        if d_new < d_slow:
            d_now = self.arm.min_obstacle_distance(self.q, d_slow)
            if d_new < d_now:
                s = (d_new - cfg.collision_stop_distance_m) / (
                    d_slow - cfg.collision_stop_distance_m
                )
                flags.add(JogStatus.COLLISION)
                scale = min(scale, max(0.0, s))
        if scale > 0.0 and self._pushes_joint_bound(p_new, r_new, dt_s):
            flags.add(JogStatus.JOINT_BOUND)
            scale = 0.0
        if scale <= 0.0:
            # stand still this tick; the target does not move either, so nothing winds up
            self._finish(flags)
            return self.q.copy()
        if scale < 1.0:
            p_new = self._fence_clip(self.p_target + self.v * (pre * scale * dt_s))
            r_new = _rotvec_matrix(self.w * (pre * scale * dt_s)) @ self.r_target
            q_new = self.q + step_q * scale

        # the IK must have reached the target; otherwise a limit binds: halt rather than drift or jump
        p_got, r_got = self.arm.fk(q_new)
        err_p = float(np.linalg.norm(p_got - p_new))
        err_r = float(np.linalg.norm(_matrix_rotvec(r_new @ r_got.T)))
        if err_p > cfg.tracking_tolerance_m or err_r > cfg.tracking_tolerance_rad:
            if self._near_joint_limit(q_new):
                why = JogStatus.JOINT_BOUND
            elif self.arm.min_obstacle_distance(q_new, d_slow) < d_slow:
                why = JogStatus.COLLISION
            else:
                why = JogStatus.HALT_SINGULARITY
            log.info(
                "IK misses the target by %.2f mm / %.2f deg: %s",
                err_p * 1e3,
                math.degrees(err_r),
                why.name,
            )
            self._halt(flags, why)
            self._finish(flags)
            return self.q.copy()

        self.q = q_new
        self.p_target, self.r_target = p_new, r_new
        self.cond = cond_new if scale == 1.0 else self.arm.condition_number(self.q)
        self._finish(flags)
        return self.q.copy()

    def _joint_brake_scale(self, qd: NDArray, flags: set[JogStatus]) -> float:
        """Scale so every joint moving towards a limit can still stop before the margin (qd <= sqrt(2 a d))."""
        cfg = self.config
        lo = self.arm.q_lower + cfg.joint_margin_rad
        hi = self.arm.q_upper - cfg.joint_margin_rad
        d = np.where(qd > 0, hi - self.q, self.q - lo)
        vmax = np.sqrt(2.0 * cfg.joint_brake_accel_rps2 * np.maximum(d, 0.0))
        speed = np.abs(qd)
        over = speed > vmax
        if not np.any(over):
            return 1.0
        flags.add(JogStatus.JOINT_BOUND)
        return float(np.min(vmax[over] / speed[over]))

    def _pushes_joint_bound(self, p_new: NDArray, r_new: NDArray, dt_s: float) -> bool:
        """Whether a joint sits on its limit margin and the target would push it further (MoveIt Servo's
        check; without it the QP holds that joint and the others drift the tool sideways)."""
        cfg = self.config
        lo = self.arm.q_lower + cfg.joint_margin_rad
        hi = self.arm.q_upper - cfg.joint_margin_rad
        at_lo = self.q - lo < 1e-3
        at_hi = hi - self.q < 1e-3
        if not (np.any(at_lo) or np.any(at_hi)):
            return False
        jac = self.arm.jacobian(self.q)
        p_now, r_now = self.arm.fk(self.q)
        err = np.concatenate([p_new - p_now, _matrix_rotvec(r_new @ r_now.T)])
        qd_free = np.linalg.lstsq(jac, err / dt_s, rcond=None)[0]
        return bool(np.any(at_hi & (qd_free > 1e-9)) or np.any(at_lo & (qd_free < -1e-9)))

    def _near_joint_limit(self, q: NDArray) -> bool:
        m = self.config.joint_margin_rad + math.radians(0.5)
        return bool(np.any(q < self.arm.q_lower + m) or np.any(q > self.arm.q_upper - m))

    def _finish(self, flags: set[JogStatus]) -> None:
        self.flags = frozenset(flags)
        self.status = next((s for s in _SEVERITY if s in flags), JogStatus.OK)
