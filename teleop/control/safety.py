"""MoveIt-Servo-style safety scaling of a jog step: fence, joint limits, singularities, the table.

Each check looks at one hazard and answers with a speed scale in [0, 1] (1: no effect) and the
status to report when it binds. :class:`~teleop.control.controller.JogController` takes the smallest
scale of a tick and reports the most severe status (:func:`teleop.control.status.most_severe`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from teleop.control.config import JogConfig
from teleop.control.status import JogStatus
from teleop.frames import matrix_to_rotvec
from teleop.sim.arm_model import ArmModel

__all__ = ["HALT_SCALE", "SafetyScaling"]

HALT_SCALE = 0.05
"""A singularity slowdown below this fraction of the jog speed halts instead (MoveIt Servo's hard
stop)."""

Scaled = tuple[float, JogStatus | None]
"""A speed scale in [0, 1] and the status to report (None when the check does not bind)."""


class SafetyScaling:
    """The safety checks of one arm under one configuration.

    Args:
        config: the thresholds (fence, joint margin and braking, singularity, collision distances).
        arm: the arm-only kinematic model (joint limits and speeds, Jacobian, obstacle distances).
    """

    def __init__(self, config: JogConfig, arm: ArmModel) -> None:
        self.config = config
        self.arm = arm
        self.fence_lo = np.array(config.fence_lower_m)
        self.fence_hi = np.array(config.fence_upper_m)
        self.joint_speed_limit = arm.max_speed_rps * config.joint_speed_fraction
        self._q_lo = arm.q_lower + config.joint_margin_rad
        self._q_hi = arm.q_upper - config.joint_margin_rad

    # -- the workspace fence -----------------------------------------------------------------------
    def fence_brake(self, v: NDArray, p: NDArray) -> tuple[NDArray, JogStatus | None]:
        """Limit the TCP velocity ``v`` [m/s] at ``p`` so the TCP can stop on the fence.

        Each component is at most sqrt(2 a d), ``d`` the distance to the fence; returns the limited
        velocity and FENCE when it binds.
        """
        a = self.config.linear_accel_mps2
        out = v.copy()
        hit = False
        for i in range(3):
            if out[i] > 0:
                vmax = math.sqrt(2.0 * a * max(0.0, self.fence_hi[i] - p[i]))
                if out[i] > vmax:
                    out[i] = vmax
                    hit = True
            elif out[i] < 0:
                vmax = math.sqrt(2.0 * a * max(0.0, p[i] - self.fence_lo[i]))
                if -out[i] > vmax:
                    out[i] = -vmax
                    hit = True
        return out, JogStatus.FENCE if hit else None

    def fence_clip(self, p_new: NDArray, p_now: NDArray) -> NDArray:
        """Keep a target inside the fence.

        A target already outside (a fence that excludes the start) may only move back in, never
        jump onto the fence.
        """
        lo = np.minimum(self.fence_lo, p_now)
        hi = np.maximum(self.fence_hi, p_now)
        return np.clip(p_new, lo, hi)

    # -- joint speeds and limits -------------------------------------------------------------------
    def twist_prescale(self, q: NDArray, v: NDArray, w: NDArray) -> Scaled:
        """The twist's scale at which no joint needs more than 90 % of its speed limit.

        Near a singularity the joint speeds a twist needs grow without bound; scaled like this, the
        QP's VelocityLimit never bends the path.
        """
        qd_free = np.linalg.lstsq(self.arm.jacobian(q), np.concatenate([v, w]), rcond=None)[0]
        need = np.abs(qd_free) / (0.9 * self.joint_speed_limit)
        if need.max() > 1.0:
            return 1.0 / float(need.max()), JogStatus.DECELERATE_SINGULARITY
        return 1.0, None

    def joint_brake(self, q: NDArray, qd: NDArray) -> Scaled:
        """The scale at which every joint moving towards a limit can stop before the margin.

        A joint may move at most at sqrt(2 a d), ``d`` its distance to the margin.
        """
        d = np.where(qd > 0, self._q_hi - q, q - self._q_lo)
        vmax = np.sqrt(2.0 * self.config.joint_brake_accel_rps2 * np.maximum(d, 0.0))
        speed = np.abs(qd)
        over = speed > vmax
        if not np.any(over):
            return 1.0, None
        return float(np.min(vmax[over] / speed[over])), JogStatus.JOINT_BOUND

    def pushes_joint_bound(self, q: NDArray, p_new: NDArray, r_new: NDArray, dt_s: float) -> bool:
        """Whether a joint sits on its limit margin and the target would push it further.

        MoveIt Servo's check: without it the QP holds that joint and the others drift the tool
        sideways.
        """
        at_lo = q - self._q_lo < 1e-3
        at_hi = self._q_hi - q < 1e-3
        if not (np.any(at_lo) or np.any(at_hi)):
            return False
        jac = self.arm.jacobian(q)
        p_now, r_now = self.arm.fk(q)
        err = np.concatenate([p_new - p_now, matrix_to_rotvec(r_new @ r_now.T)])
        qd_free = np.linalg.lstsq(jac, err / dt_s, rcond=None)[0]
        return bool(np.any(at_hi & (qd_free > 1e-9)) or np.any(at_lo & (qd_free < -1e-9)))

    def near_joint_limit(self, q: NDArray) -> bool:
        """Whether a joint is within the margin (plus half a degree) of its limit."""
        m = self.config.joint_margin_rad + math.radians(0.5)
        return bool(np.any(q < self.arm.q_lower + m) or np.any(q > self.arm.q_upper - m))

    # -- singularities -----------------------------------------------------------------------------
    def singularity(self, cond_new: float, cond_now: float) -> Scaled:
        """Slow down motion towards a singularity, linearly down to a halt.

        Motion is towards a singularity when the Jacobian condition number rises past the
        decelerate threshold; the scale reaches 0 at the halt threshold.
        """
        cfg = self.config
        if not (cond_new > cfg.singularity_decelerate_cond and cond_new > cond_now):
            return 1.0, None
        s = (cfg.singularity_halt_cond - cond_new) / (
            cfg.singularity_halt_cond - cfg.singularity_decelerate_cond
        )
        if s <= HALT_SCALE:  # the slowdown has all but stopped the arm: call it a halt, and hold
            return 0.0, JogStatus.HALT_SINGULARITY
        return s, JogStatus.DECELERATE_SINGULARITY

    # -- the table and the floor -------------------------------------------------------------------
    def collision(self, q_new: NDArray, q_now: NDArray) -> Scaled:
        """Slow down motion towards the table or floor, linearly down to a stop.

        The slowdown starts at the slowdown distance and stops the arm at the stop distance.
        """
        cfg = self.config
        d_slow = cfg.collision_slowdown_distance_m
        d_new = self.arm.min_obstacle_distance(q_new, d_slow)
        if d_new >= d_slow:
            return 1.0, None
        d_now = self.arm.min_obstacle_distance(q_now, d_slow)
        if d_new >= d_now:
            return 1.0, None
        s = (d_new - cfg.collision_stop_distance_m) / (d_slow - cfg.collision_stop_distance_m)
        return max(0.0, s), JogStatus.COLLISION

    def near_obstacle(self, q: NDArray) -> bool:
        """Whether the arm is inside the collision slowdown distance."""
        d_slow = self.config.collision_slowdown_distance_m
        return self.arm.min_obstacle_distance(q, d_slow) < d_slow
