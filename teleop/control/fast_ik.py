"""``FastIK``: the controller's 6-variable IK QP built directly; the same numbers as mink's.

:class:`~teleop.control.controller.JogController` solves one small QP per moving tick: minimise
``½ Δqᵀ H Δq + cᵀ Δq`` subject to ``G Δq ≤ h`` over the 6 joint displacements, with a FrameTask on
the TCP, a DampingTask, the Levenberg–Marquardt ``damping``, a ConfigurationLimit, a VelocityLimit
and a CollisionAvoidanceLimit (and, while a box is held, a second one: the held box's, see
:mod:`teleop.control.held_box`), solved by daqp. ``mink.solve_ik`` assembles it generically (task
and limit objects, a ``qpsolvers.Problem``, its checks and unpacking). This module assembles the
same QP with the same floating-point operations in the same order, from the same mink objects:

- what does not depend on the state is computed once: the DampingTask's rows and error, the
  ConfigurationLimit's and the VelocityLimit's matrices, the VelocityLimit's bounds per ``dt``;
- what does is computed as mink computes it: the forward kinematics (``Configuration.update``),
  the frame error and Jacobian (mink's compiled Lie-group functions), the joint-limit bounds
  (``mj_differentiatePos``), the collision rows of each CollisionAvoidanceLimit (mink's own
  computation, behind a broadphase that drops only pairs mink would skip);
- daqp is called with the arguments ``qpsolvers`` would pass it.

So ``FastIK.solve`` returns what ``mink.solve_ik`` returns, bit for bit (tests/teleop/control/
test_fast_ik.py checks it on random states; mink stays the reference).
"""

from __future__ import annotations

import enum
from ctypes import c_int

import daqp
import mink
import mujoco
import numpy as np
from mink.limits.collision_avoidance_limit import compute_contact_normal_jacobian
from numpy.typing import NDArray

from teleop.errors import TeleopError

try:  # mink's compiled SE(3) helpers, as mink itself uses them when present
    from mink.lie import _lie_ops_c as _native
except ImportError:  # pragma: no cover - a mink build without the C extension
    _native = None  # type: ignore[assignment]


class IKBackend(enum.Enum):
    """How :class:`~teleop.control.controller.JogController` builds and solves its IK QP."""

    FAST = "fast"
    """:class:`FastIK`: the same QP assembled directly (the default)."""
    MINK = "mink"
    """``mink.solve_ik``: the generic build, the reference."""


class _CollisionRows:
    """One CollisionAvoidanceLimit's rows of the QP, from row ``row0``: mink's
    ``compute_qp_inequalities`` written into preallocated arrays, behind a broadphase equivalent
    to mink's (a pair it drops is farther than the detection distance, so mink's loop, with or
    without its own broadphase, would skip it too), with static planes' normals precomputed."""

    def __init__(self, coll: mink.CollisionAvoidanceLimit, model: mujoco.MjModel, row0: int):
        self.coll, self.model, self.row0 = coll, model, row0
        self.written: list[int] = []
        margin = coll.collision_detection_distance
        slack = 1e-9  # keep a pair mink's own test keeps, whatever the rounding
        self._ss_idx, self._ss_g1, self._ss_g2 = coll._ss_idx, coll._ss_g1, coll._ss_g2
        self._ss_bound2 = (coll._ss_rsum + margin + slack) ** 2
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        planes = coll._pg_plane
        static = model.body_weldid[model.geom_bodyid[planes]] == 0 if planes.size else []
        self._pg_static = bool(np.all(static))
        self._pg_idx, self._pg_plane, self._pg_other = coll._pg_idx, planes, coll._pg_other
        self._pg_normal = data.geom_xmat[planes][:, [2, 5, 8]]
        self._pg_offset = np.einsum("ij,ij->i", self._pg_normal, data.geom_xpos[planes])
        self._pg_bound = margin + coll._pg_rother + slack
        self._keep_idx = coll._keep_idx

    def _survivors(self, data: mujoco.MjData) -> list[int]:
        xpos = data.geom_xpos
        out = [self._keep_idx]
        if self._ss_idx.size:
            d = xpos[self._ss_g1] - xpos[self._ss_g2]
            out.append(self._ss_idx[np.einsum("ij,ij->i", d, d) <= self._ss_bound2])
        if self._pg_idx.size:
            if self._pg_static:
                signed = np.einsum("ij,ij->i", self._pg_normal, xpos[self._pg_other])
                signed -= self._pg_offset
            else:
                normal = data.geom_xmat[self._pg_plane][:, [2, 5, 8]]
                signed = np.einsum("ij,ij->i", normal, xpos[self._pg_other] - xpos[self._pg_plane])
            out.append(self._pg_idx[signed <= self._pg_bound])
        return np.concatenate(out).tolist()

    def write(self, data: mujoco.MjData, G: NDArray, h: NDArray, dt: float) -> None:
        """mink's CollisionAvoidanceLimit.compute_qp_inequalities, into rows row0... of G, h."""
        coll, model, r0 = self.coll, self.model, self.row0
        for i in self.written:
            G[r0 + i] = 0.0
            h[r0 + i] = np.inf
        written = []
        distmax = coll.collision_detection_distance
        min_dist = coll.minimum_distance_from_collisions
        gain, relaxation = coll.gain, coll.bound_relaxation
        fromto, normal, jac1, jac2 = coll._fromto, coll._normal, coll._jac1, coll._jac2
        pairs = coll.geom_id_pairs
        for idx in self._survivors(data):
            g1, g2 = pairs[idx]
            dist = mujoco.mj_geomDistance(model, data, g1, g2, distmax, fromto)
            if abs(dist - distmax) < 1e-12:
                continue
            row = compute_contact_normal_jacobian(model, data, g1, g2, fromto, normal, jac1, jac2)
            if dist > min_dist:
                h[r0 + idx] = (gain * (dist - min_dist) / dt) + relaxation
            else:
                h[r0 + idx] = relaxation
            sign = -1.0 if dist >= 0 else 1.0
            G[r0 + idx] = sign * row
            written.append(idx)
        self.written = written


class FastIK:
    """The controller's IK problem, assembled directly (see the module docstring).

    Args:
        configuration: the mink configuration the controller updates.
        frame_task: the TCP FrameTask (its target is set by :meth:`solve`).
        damping_task: the DampingTask.
        limits: ``[ConfigurationLimit, VelocityLimit, CollisionAvoidanceLimit]``, optionally with
            a second CollisionAvoidanceLimit (the held box's; :meth:`set_held_limit` sets or
            drops it later).
        damping: the global Levenberg–Marquardt damping of ``mink.solve_ik``.

    Raises:
        TeleopError: when the tasks or limits are not the ones this fast path reproduces.
    """

    def __init__(
        self,
        configuration: mink.Configuration,
        frame_task: mink.FrameTask,
        damping_task: mink.DampingTask,
        limits: list,
        damping: float,
    ) -> None:
        if _native is None:
            raise TeleopError("FastIK needs mink's compiled Lie-group extension (mink.lie)")
        kinds = tuple(type(lim) for lim in limits)
        base = (mink.ConfigurationLimit, mink.VelocityLimit, mink.CollisionAvoidanceLimit)
        if kinds not in (base, (*base, mink.CollisionAvoidanceLimit)):
            raise TeleopError(
                "FastIK: expected limits [ConfigurationLimit, VelocityLimit, "
                "CollisionAvoidanceLimit] and optionally a second CollisionAvoidanceLimit, "
                f"got {[k.__name__ for k in kinds]}"
            )
        model = configuration.model
        if model.neq > 0 or model.nq != model.nv:
            raise TeleopError("FastIK: only a model of hinge/slide joints without equalities")
        self.configuration = configuration
        self.frame_task = frame_task
        self.model = model
        self.nv = nv = model.nv
        self.damping = float(damping)
        self._frame_id = configuration._resolve_frame_id(frame_task.frame_name, "site")
        if frame_task.frame_type != "site":
            raise TeleopError(
                f"FastIK: the frame task must be on a site, got {frame_task.frame_type}"
            )
        # DampingTask: error 0, Jacobian I (gain 0, no LM term): its weighted rows never change.
        d_err = damping_task.compute_error(configuration)
        d_jac = damping_task.compute_jacobian(configuration)
        self._d_w, self._d_e, self._d_mu = damping_task._weighted_residual(d_err, d_jac)
        self._conf, self._vel, self._coll = limits[:3]
        conf = self._conf
        if conf.projection_matrix is None or len(conf._ball_qposadr):
            raise TeleopError("FastIK: the ConfigurationLimit must bound hinge joints only")
        self._conf_g = [conf.projection_matrix, -conf.projection_matrix]
        self._vel_g = np.vstack([self._vel.projection_matrix, -self._vel.projection_matrix])
        self._vel_h: dict[float, NDArray] = {}
        self._dq_max = np.empty(nv)
        self._dq_min = np.empty(nv)
        # check_limits only logs; skip its call while every joint is inside its range
        tol = 1e-6
        rng = configuration._limited_range
        self._lim_adr = configuration._limited_qposadr
        self._lim_lo, self._lim_hi = rng[:, 0] - tol, rng[:, 1] + tol
        # the inequality rows: configuration (2 nv), velocity (2 nv), collision pairs (the arm's,
        # then the held box's while one is held: mink.solve_ik stacks its limits in this order)
        n_c, n_v = 2 * len(conf.indices), self._vel_g.shape[0]
        self._row_coll = n_c + n_v
        self._n_c = n_c
        self._arm_rows = _CollisionRows(self._coll, model, self._row_coll)
        self._held: mink.CollisionAvoidanceLimit | None = None
        self._blocks = [self._arm_rows]
        self._allocate()
        if len(limits) == 4:
            self.set_held_limit(limits[3])

    def _allocate(self) -> None:
        """The inequality arrays for the current blocks (configuration and velocity rows set)."""
        n_c, r0 = self._n_c, self._row_coll
        n = self._blocks[-1].row0 + self._blocks[-1].coll.max_num_contacts
        self._G = np.zeros((n, self.nv))
        self._G[:n_c] = np.vstack(self._conf_g)
        self._G[n_c:r0] = self._vel_g
        self._h = np.full(n, np.inf)
        self._blower = np.full(n, -1e30)
        self._sense = np.zeros(n, dtype=c_int)
        for block in self._blocks:
            block.written = []

    @property
    def held_limit(self) -> mink.CollisionAvoidanceLimit | None:
        """The extra CollisionAvoidanceLimit after the arm's (the held box's), or None."""
        return self._held

    def set_held_limit(self, limit: mink.CollisionAvoidanceLimit | None) -> None:
        """Add (or, with None, drop) a second CollisionAvoidanceLimit after the arm's: the QP
        becomes the one ``mink.solve_ik`` builds from ``[*limits, limit]``.

        Its broadphase is taken from ``limit`` as built, so rebuild the limit (and call this
        again) whenever a geom it pairs changes size (``geom_rbound``); a change of pose
        (``geom_pos``, ``geom_quat``) needs nothing.
        """
        if limit is self._held:
            return
        if limit is not None and type(limit) is not mink.CollisionAvoidanceLimit:
            raise TeleopError(
                f"FastIK: expected a CollisionAvoidanceLimit, got {type(limit).__name__}"
            )
        if limit is not None and limit.model is not self.model:
            raise TeleopError("FastIK: the held limit must be on the configuration's model")
        self._held = limit
        self._blocks = [self._arm_rows]
        if limit is not None:
            r0 = self._row_coll + self._coll.max_num_contacts
            self._blocks.append(_CollisionRows(limit, self.model, r0))
        self._allocate()

    def _velocity_bounds(self, dt: float) -> NDArray:
        h = self._vel_h.get(dt)
        if h is None:
            lim = self._vel.limit
            h = self._vel_h[dt] = np.hstack([dt * lim, dt * lim])
        return h

    @staticmethod
    def target(p: NDArray, r: NDArray) -> NDArray:
        """The pose (p, r) as mink's ``SE3.from_rotation_and_translation(SO3.from_matrix(r), p)``
        stores it (wxyz quaternion by ``mju_mat2Quat``, then the position), without the objects."""
        out = np.empty(7)
        mujoco.mju_mat2Quat(out[:4], np.ascontiguousarray(r, dtype=np.float64).ravel())
        out[4:] = p
        return out

    def solve(self, q: NDArray, target_wxyz_xyz: NDArray, dt: float) -> NDArray | None:
        """Joint velocity [rad/s] towards the TCP pose ``target_wxyz_xyz`` (wxyz quaternion, then
        position), from joint angles ``q``; ``None`` when the QP has no solution (mink's
        ``NoSolutionFound``)."""
        cfg = self.configuration
        model, data = self.model, cfg.data
        cfg.update(q)
        lq = cfg.q[self._lim_adr]
        if (lq < self._lim_lo).any() or (lq > self._lim_hi).any():
            cfg.check_limits(safety_break=False)  # logs the violation as mink.solve_ik does
        # FrameTask (mink.tasks.frame_task._error_and_jacobian, Task._weighted_residual)
        task = self.frame_task
        fid = self._frame_id
        frame = _native.xmat_xpos_to_wxyz_xyz(data.site_xmat[fid], data.site_xpos[fid])
        jac = cfg.get_frame_jacobian(fid, "site")
        error = _native.se3_rminus(target_wxyz_xyz, frame)
        jacobian = -_native.se3_jlog(_native.se3_inverse_multiply(target_wxyz_xyz, frame)) @ jac
        cost = task.cost
        w_err = cost * (-task.gain * error)
        w_jac = cost[:, None] * jacobian
        mu = task.lm_damping * float(w_err @ w_err)
        # objective (mink.solve_ik._compute_qp_objective)
        W = np.vstack([w_jac, self._d_w])
        H = W.T @ W
        c = -(np.concatenate([w_err, self._d_e]) @ W)
        mu_total = 0.0
        mu_total += mu
        mu_total += self._d_mu
        H.flat[:: self.nv + 1] += self.damping + mu_total
        # inequalities (ConfigurationLimit, VelocityLimit, CollisionAvoidanceLimit)
        conf = self._conf
        mujoco.mj_differentiatePos(
            m=model, qvel=self._dq_max, dt=1.0, qpos1=cfg.q, qpos2=conf.upper
        )
        mujoco.mj_differentiatePos(
            m=model, qvel=self._dq_min, dt=1.0, qpos1=conf.lower, qpos2=cfg.q
        )
        n_c, h = self._n_c, self._h
        h[: n_c // 2] = conf.gain * self._dq_max[conf.indices]
        h[n_c // 2 : n_c] = conf.gain * self._dq_min[conf.indices]
        h[n_c : self._row_coll] = self._velocity_bounds(dt)
        for block in self._blocks:
            block.write(data, self._G, h, dt)
        # daqp as qpsolvers.solvers.daqp_.daqp_solve_problem calls it
        x, _obj, exitflag, _info = daqp.solve(
            H, c, self._G, h, self._blower, self._sense, primal_start=None
        )
        if exitflag <= 0:
            return None
        v: NDArray = x / dt
        return v
