"""teleop.frames: quaternion order, matrix ↔ quaternion, rotation vectors, checked with MuJoCo."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from teleop import frames as fr
from teleop.errors import TeleopError

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
quat_raw = hnp.arrays(np.float64, 4, elements=finite).filter(lambda q: np.linalg.norm(q) > 1e-3)
unit_quat = quat_raw.map(lambda q: q / np.linalg.norm(q))
vec3 = hnp.arrays(np.float64, 3, elements=finite)


def _mj_matrix(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    return m.reshape(3, 3)


def test_order_conversion_on_a_known_quaternion():
    assert fr.wxyz_to_xyzw([1.0, 2.0, 3.0, 4.0]).tolist() == [2.0, 3.0, 4.0, 1.0]
    batch = np.arange(12.0).reshape(3, 4)
    assert fr.wxyz_to_xyzw(batch).tolist() == [[1, 2, 3, 0], [5, 6, 7, 4], [9, 10, 11, 8]]


@given(unit_quat)
def test_matrix_to_quat_inverts_mujocos_quat_to_matrix_up_to_sign(q):
    back = fr.matrix_to_quat(_mj_matrix(q))
    assert np.allclose(back, q, atol=1e-9) or np.allclose(back, -q, atol=1e-9)
    assert back[0] >= -1e-12  # canonical sign: w ≥ 0 (up to round-off)


def test_matrix_to_quat_broadcasts_over_batches():
    qs = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [math.cos(0.3), 0, 0, math.sin(0.3)]])
    got = fr.matrix_to_quat(np.stack([_mj_matrix(q) for q in qs]))
    assert got.shape == (3, 4)
    assert np.allclose(got, qs, atol=1e-12)


@given(vec3)
def test_rotvec_to_matrix_matches_mujocos_axis_angle(v):
    angle = float(np.linalg.norm(v))
    if angle < 1e-6:
        assert np.allclose(fr.rotvec_to_matrix(v), np.eye(3), atol=1e-6)
        return
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, v / angle, angle)
    assert np.allclose(fr.rotvec_to_matrix(v), _mj_matrix(q), atol=1e-9)


@given(vec3.filter(lambda v: np.linalg.norm(v) < math.pi - 1e-3))
def test_matrix_to_rotvec_inverts_rotvec_to_matrix(v):
    assert np.allclose(fr.matrix_to_rotvec(fr.rotvec_to_matrix(v)), v, atol=1e-8)


def test_rotation_vectors_near_zero_and_near_pi():
    tiny = np.array([1e-10, -2e-10, 3e-11])
    assert np.allclose(fr.matrix_to_rotvec(fr.rotvec_to_matrix(tiny)), tiny, rtol=1e-6, atol=0)
    half_turn = np.array([0.0, math.pi, 0.0])
    back = fr.matrix_to_rotvec(fr.rotvec_to_matrix(half_turn))
    # about +y or -y by pi: the same rotation
    assert np.allclose(np.abs(back), np.abs(half_turn), atol=1e-6)
    assert np.allclose(fr.rotvec_to_matrix(back), fr.rotvec_to_matrix(half_turn), atol=1e-9)


def test_bad_shapes_are_named():
    with pytest.raises(
        TeleopError,
        match=r"wxyz_to_xyzw: expected an array of shape \(\.\.\., 4\), got shape \(3,\)",
    ):
        fr.wxyz_to_xyzw([1, 0, 0])
    with pytest.raises(
        TeleopError, match=r"matrix_to_quat: expected an array of shape \(\.\.\., 3, 3\)"
    ):
        fr.matrix_to_quat(np.eye(4))


def test_relative_rotvec_is_the_world_turn_from_b_to_a():
    from teleop.frames import relative_rotvec

    def quat(axis, angle):
        axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])

    b = quat([0, 1, 0], 0.4)
    turn = quat([0, 0, 1], 0.3)  # applied in the world frame: a = turn ⊗ b
    w1, x1, y1, z1 = turn
    w2, x2, y2, z2 = b
    a = np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
    np.testing.assert_allclose(relative_rotvec(a, b), [0, 0, 0.3], atol=1e-12)
    np.testing.assert_allclose(relative_rotvec(-a, b), [0, 0, 0.3], atol=1e-12)  # q and -q
    np.testing.assert_allclose(relative_rotvec(b, b), 0.0, atol=1e-12)
    big = quat([1, 0, 0], 3.0)  # beyond pi one way is 2 pi - angle the other way
    np.testing.assert_allclose(np.linalg.norm(relative_rotvec(big, quat([1, 0, 0], -3.0))),
                               2 * np.pi - 6.0, atol=1e-12)  # fmt: skip
