"""Tests of teleop/control/fast_ik.py: the directly built IK QP equals mink.solve_ik, bit for bit.

Stated tolerance: none. On random states (joint angles over the whole range, targets a few mm and
mrad away, several tick lengths) the fast path returns exactly mink's joint velocities, and every
golden script re-run with it is bit-identical to its re-run with mink (the stored files, written
on another machine, differ from either re-run by ~1e-16: within the golden tolerance).
"""

from __future__ import annotations

from pathlib import Path

import mink
import numpy as np
import pytest

from teleop.commands.script import parse_command_script
from teleop.control.config import JogConfig, JogMode
from teleop.control.controller import JogController
from teleop.control.fast_ik import FastIK, IKBackend
from teleop.control.script_runner import run_script
from teleop.control.trajectory import Trajectory
from teleop.errors import TeleopError
from teleop.frames import rotvec_to_matrix
from teleop.sim.cell import Cell

GOLDEN = sorted((Path(__file__).resolve().parents[2] / "golden").glob("*.npz"))


@pytest.fixture(scope="module")
def controllers():
    cell = Cell()
    return JogController(cell, ik_backend=IKBackend.MINK), JogController(cell)


def test_fast_path_equals_mink_solve_ik_on_random_states(controllers):
    ref, fast = controllers
    assert ref.fast_ik is None and isinstance(fast.fast_ik, FastIK)
    rng = np.random.default_rng(20261215)
    lo, hi = ref.configuration.model.jnt_range[:6].T
    n_coll = 0
    for i in range(400):
        # mostly inside the margins, some beyond them (the joint-limit rows bind)
        q = rng.uniform(lo + 0.02, hi - 0.02) if i % 4 else rng.uniform(lo, hi)
        p, r = ref.arm.fk(q)
        p2 = p + rng.normal(0, 0.004, 3)
        r2 = rotvec_to_matrix(rng.normal(0, 0.01, 3)) @ r
        dt = (0.01, 0.005, 0.02)[i % 3]
        ref.q = q
        want = ref._solve(p2, r2, dt)
        target = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r2), p2)
        np.testing.assert_array_equal(FastIK.target(p2, r2), target.wxyz_xyz)
        got = fast.fast_ik.solve(q, FastIK.target(p2, r2), dt)
        assert (want is None) == (got is None), f"state {i}"
        if want is not None:
            np.testing.assert_array_equal(got, want, err_msg=f"state {i}")
        n_coll += int(np.isfinite(fast.fast_ik._h[fast.fast_ik._row_coll :]).any())
    assert n_coll > 10  # the collision rows were exercised


def _rerun(stored: Trajectory, backend: IKBackend) -> Trajectory:
    cfg = JogConfig(
        mode=JogMode(stored.mode),
        linear_speed_mps=stored.linear_speed_mps,
        angular_speed_rps=stored.angular_speed_rps,
    )
    cell = Cell()
    jog = JogController(cell, cfg, ik_backend=backend)
    run = run_script(parse_command_script(stored.script), cell=cell, controller=jog)
    return Trajectory.from_run(
        run,
        linear_speed_mps=stored.linear_speed_mps,
        angular_speed_rps=stored.angular_speed_rps,
        decimate=stored.decimate,
    )


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_golden_runs_are_bit_identical_with_either_backend(path):
    stored = Trajectory.load(path)
    fast, ref = _rerun(stored, IKBackend.FAST), _rerun(stored, IKBackend.MINK)
    for name in ("t_s", "tcp_pos_m", "tcp_quat_wxyz", "q_rad"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name), err_msg=name)
    assert fast.status == ref.status and fast.attached == ref.attached
    assert stored.differences(fast) == []  # and within the golden tolerance of the stored file


def test_fast_path_refuses_limits_it_does_not_reproduce(controllers):
    ref, _ = controllers
    with pytest.raises(TeleopError, match="expected limits \\[ConfigurationLimit"):
        FastIK(ref.configuration, ref.frame_task, ref.damping_task, ref.limits[:2], 1e-6)
