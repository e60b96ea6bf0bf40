"""teleop.control.safety.SafetyScaling: each check's scale and status, on the real arm model."""

from __future__ import annotations

import numpy as np
import pytest

from teleop.control.config import JogConfig
from teleop.control.safety import HALT_SCALE, SafetyScaling
from teleop.control.status import FAULTS, SEVERITY, JogStatus, most_severe
from teleop.sim.arm_model import ArmModel


@pytest.fixture(scope="module")
def safety() -> SafetyScaling:
    return SafetyScaling(JogConfig(), ArmModel())


def test_fence_brake_lets_the_tcp_stop_on_the_fence(safety):
    cfg = safety.config
    p = np.array([cfg.fence_upper_m[0] - 0.01, 0.0, 0.5])
    v, why = safety.fence_brake(np.array([0.1, -0.1, 0.0]), p)
    assert why is JogStatus.FENCE
    assert v[0] == pytest.approx(np.sqrt(2 * cfg.linear_accel_mps2 * 0.01))  # braking distance 1 cm
    assert v[1] == -0.1  # far from the fence in y: untouched
    free, none = safety.fence_brake(np.array([0.01, 0.0, 0.0]), np.array([0.5, 0.0, 0.5]))
    assert none is None and free.tolist() == [0.01, 0.0, 0.0]


def test_fence_clip_keeps_a_target_inside_or_lets_it_move_back_in(safety):
    hi = np.array(safety.config.fence_upper_m)
    inside = np.array([0.5, 0.0, 0.5])
    assert safety.fence_clip(hi + 0.1, inside).tolist() == hi.tolist()
    outside = hi + 0.05
    assert safety.fence_clip(hi + 0.02, outside).tolist() == (hi + 0.02).tolist()


def test_singularity_slows_down_linearly_and_halts_near_the_halt_threshold(safety):
    cfg = safety.config
    mid = (cfg.singularity_decelerate_cond + cfg.singularity_halt_cond) / 2
    assert safety.singularity(mid, mid - 1) == (0.5, JogStatus.DECELERATE_SINGULARITY)
    assert safety.singularity(mid, mid + 1) == (1.0, None)  # moving away: no slowdown
    almost = cfg.singularity_halt_cond - HALT_SCALE * (
        cfg.singularity_halt_cond - cfg.singularity_decelerate_cond
    )
    assert safety.singularity(almost + 1e-6, 0.0) == (0.0, JogStatus.HALT_SINGULARITY)
    assert safety.singularity(cfg.singularity_decelerate_cond - 1, 0.0) == (1.0, None)


def test_joint_brake_scales_a_joint_rushing_at_its_limit(safety):
    arm = safety.arm
    q = (arm.q_lower + arm.q_upper) / 2
    assert safety.joint_brake(q, np.full(6, 0.01)) == (1.0, None)
    near = q.copy()
    near[0] = arm.q_upper[0] - safety.config.joint_margin_rad - 1e-3
    qd = np.zeros(6)
    qd[0] = 1.0
    scale, why = safety.joint_brake(near, qd)
    assert why is JogStatus.JOINT_BOUND and 0.0 < scale < 0.1
    assert safety.near_joint_limit(near) and not safety.near_joint_limit(q)


def test_the_most_severe_status_wins():
    assert most_severe(set()) is JogStatus.OK
    assert most_severe({JogStatus.TIMEOUT, JogStatus.FENCE}) is JogStatus.FENCE
    # a fault stop outranks every motion hazard; of those, a singularity halt is the worst
    assert most_severe(set(SEVERITY)) is SEVERITY[0] is JogStatus.GLOVE_LOST
    assert most_severe(set(SEVERITY) - FAULTS) is JogStatus.HALT_SINGULARITY
    assert JogStatus.OK not in SEVERITY and len(SEVERITY) == len(JogStatus) - 1
