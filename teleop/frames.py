"""The one home of teleop's rotation maths: quaternion order, matrix ↔ quaternion, rotation vectors.

MuJoCo (and mink's ``SE3``/``SO3`` ``wxyz`` fields) store a unit quaternion as ``w, x, y, z``;
Rerun's ``Transform3D``/``Quaternion`` take ``x, y, z, w``. Convert ONLY with :func:`wxyz_to_xyzw`.
Rotations are active (``R @ v`` turns the vector ``v``); angles in radians. The jogging controller
integrates and compares orientations with :func:`rotvec_to_matrix` and :func:`matrix_to_rotvec`,
and reports them as quaternions with :func:`matrix_to_quat`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teleop.errors import TeleopError

__all__ = ["matrix_to_quat", "matrix_to_rotvec", "rotvec_to_matrix", "wxyz_to_xyzw"]

_EPS = 1e-12


def wxyz_to_xyzw(q: ArrayLike) -> NDArray[np.float64]:
    """MuJoCo order ``(w, x, y, z)`` → Rerun order ``(x, y, z, w)``, over shape ``(..., 4)``."""
    a = np.asarray(q, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 4:
        raise TeleopError(f"wxyz_to_xyzw: expected an array of shape (..., 4), got shape {a.shape}")
    return np.concatenate([a[..., 1:], a[..., :1]], axis=-1)


def matrix_to_quat(m: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion (``w ≥ 0``) of a rotation matrix ``(..., 3, 3)``, wxyz (Shepperd)."""
    r = np.asarray(m, dtype=np.float64)
    if r.ndim < 2 or r.shape[-2:] != (3, 3):
        raise TeleopError(
            f"matrix_to_quat: expected an array of shape (..., 3, 3), got shape {r.shape}"
        )
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    tr = m00 + m11 + m22
    d21 = r[..., 2, 1] - r[..., 1, 2]
    d02 = r[..., 0, 2] - r[..., 2, 0]
    d10 = r[..., 1, 0] - r[..., 0, 1]
    s01 = r[..., 0, 1] + r[..., 1, 0]
    s02 = r[..., 0, 2] + r[..., 2, 0]
    s12 = r[..., 1, 2] + r[..., 2, 1]
    pivots = np.stack([1 + tr, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    # four candidate formulas; pick per element the one with the largest (best-conditioned) pivot
    cand = np.stack(
        [
            np.stack([pivots[..., 0], d21, d02, d10], -1),
            np.stack([d21, pivots[..., 1], s01, s02], -1),
            np.stack([d02, s01, pivots[..., 2], s12], -1),
            np.stack([d10, s02, s12, pivots[..., 3]], -1),
        ],
        axis=-2,
    )
    best = np.argmax(pivots, axis=-1)
    q = np.take_along_axis(cand, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    # q and -q are the same rotation: the sign of the first non-zero component decides
    first = np.argmax(np.abs(q) > _EPS, axis=-1)
    lead = np.take_along_axis(q, first[..., None], axis=-1)
    return np.where(lead < 0, -q, q)


def rotvec_to_matrix(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrix of the rotation vector ``w`` (axis × angle [rad], shape (3,); Rodrigues)."""
    theta = float(np.linalg.norm(w))
    if theta < 1e-12:
        return np.eye(3)
    k = w / theta
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * kx + (1.0 - math.cos(theta)) * (kx @ kx)


def matrix_to_rotvec(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vector (angle in [0, π]) of the rotation matrix ``r`` (shape (3, 3))."""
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


def relative_rotvec(a_wxyz: ArrayLike, b_wxyz: ArrayLike) -> NDArray[np.float64]:
    """The rotation vector [rad] of ``a ⊗ b⁻¹``: the world-frame turn taking orientation ``b`` to
    orientation ``a`` (unit quaternions, wxyz; angle in ``[0, π]``: ``q`` and ``-q`` agree)."""
    w1, x1, y1, z1 = np.asarray(a_wxyz, dtype=np.float64)
    w2, x2, y2, z2 = np.asarray(b_wxyz, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])
    q = np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
    q /= np.linalg.norm(q)
    if q[0] < 0:  # the same rotation with w >= 0: the shorter way round
        q = -q
    w, xyz = min(q[0], 1.0), q[1:]
    s = float(np.linalg.norm(xyz))
    if s < 1e-9:
        return (2.0 / w) * xyz
    return (2.0 * np.arctan2(s, w) / s) * xyz
