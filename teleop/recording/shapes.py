"""A MuJoCo model as Rerun entities: one path per body, one shape per primitive geom.

Bodies become ``world/<body>`` (escaped names; an unnamed element is ``body<i>``/``geom<i>``)
and geoms ``world/<body>/<geom>``, each placed by a static ``Transform3D`` of its pose in its
body. Quaternions go through :mod:`teleop.frames` (MuJoCo wxyz → Rerun xyzw).
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

import numpy as np
import rerun as rr
from numpy.typing import ArrayLike, NDArray

from teleop.frames import wxyz_to_xyzw

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

__all__ = ["BodyLayout", "Shape", "geom_entities", "geom_shape", "pose"]

log = logging.getLogger(__name__)

PLANE_HALF_EXTENT_M = 5.0
"""An infinite MuJoCo plane (size 0) is drawn as a 10 m square."""
PLANE_THICKNESS_M = 0.001
"""A plane is drawn as a thin box whose top face is the plane."""

Shape: TypeAlias = rr.Boxes3D | rr.Ellipsoids3D | rr.Capsules3D | rr.Cylinders3D
"""The Rerun archetypes a geom is drawn as."""


def element_name(model: mujoco.MjModel, kind: str, i: int) -> str:
    """The name of body/geom ``i``, or ``<kind><i>`` when it has none."""
    name: str = getattr(model, kind)(i).name
    return name if name else f"{kind}{i}"


def pose(pos_m: ArrayLike, quat_wxyz: ArrayLike) -> rr.Transform3D:
    """A Rerun transform from a MuJoCo position [m] and quaternion (w, x, y, z)."""
    xyzw = wxyz_to_xyzw(np.asarray(quat_wxyz, dtype=np.float64))
    return rr.Transform3D(translation=pos_m, quaternion=rr.Quaternion(xyzw=xyzw))


@dataclass(frozen=True)
class BodyLayout:
    """The entity path of every body of a model, and which bodies can move.

    Attributes:
        nbody: the model's body count (body 0 is the world).
        paths: ``world/<body>`` for every body, by body id.
        moving: ids of the bodies that can move (not welded to the world, or mocap).
        moving_paths: their entity paths, in the order of ``moving``.
    """

    nbody: int
    paths: tuple[str, ...]
    moving: NDArray[np.intp]
    moving_paths: tuple[str, ...]

    @classmethod
    def of(cls, model: mujoco.MjModel) -> BodyLayout:
        """The layout of ``model``."""
        paths = tuple(
            "world/" + rr.escape_entity_path_part(element_name(model, "body", b))
            for b in range(model.nbody)
        )
        moving = [
            b
            for b in range(1, model.nbody)
            if model.body_weldid[b] != 0 or model.body_mocapid[b] >= 0
        ]
        return cls(
            nbody=int(model.nbody),
            paths=paths,
            moving=np.asarray(moving, dtype=np.intp),
            moving_paths=tuple(paths[b] for b in moving),
        )

    def fixed_poses(self, data: mujoco.MjData) -> Iterator[tuple[str, rr.Transform3D]]:
        """The (static) world pose of each body welded to the world, after kinematics."""
        moving = set(self.moving.tolist())
        for b in range(1, self.nbody):
            if b not in moving:
                yield self.paths[b], pose(data.xpos[b], data.xquat[b])


def geom_entities(
    model: mujoco.MjModel, layout: BodyLayout
) -> Iterator[tuple[str, rr.Transform3D, Shape]]:
    """Entity path, local pose and shape of every visible geom that can be drawn.

    Invisible geoms (alpha 0) are skipped; meshes, height fields and SDFs too (logged at INFO).
    """
    for g in range(model.ngeom):
        matid = model.geom_matid[g]
        rgba = model.mat_rgba[matid] if matid >= 0 else model.geom_rgba[g]
        if rgba[3] <= 0:
            continue
        shape = geom_shape(model, g, rgba)
        name = element_name(model, "geom", g)
        if shape is None:
            log.info(
                "geom %s: type %d is not drawn (only primitive shapes are)",
                name,
                int(model.geom_type[g]),
            )
            continue
        entity = f"{layout.paths[model.geom_bodyid[g]]}/{rr.escape_entity_path_part(name)}"
        yield entity, pose(model.geom_pos[g], model.geom_quat[g]), shape


def geom_shape(model: mujoco.MjModel, g: int, rgba: ArrayLike) -> Shape | None:
    """Geom ``g`` as a Rerun shape in its own frame, or ``None`` for a type that is not drawn."""
    import mujoco

    gt = mujoco.mjtGeom
    typ = int(model.geom_type[g])
    size = model.geom_size[g]
    color = [np.clip(np.round(np.asarray(rgba) * 255), 0, 255).astype(np.uint8)]
    solid = rr.components.FillMode.Solid
    if typ == gt.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_PLANE:
        hx = size[0] if size[0] > 0 else PLANE_HALF_EXTENT_M
        hy = size[1] if size[1] > 0 else PLANE_HALF_EXTENT_M
        return rr.Boxes3D(
            half_sizes=[[hx, hy, PLANE_THICKNESS_M / 2]],
            centers=[[0.0, 0.0, -PLANE_THICKNESS_M / 2]],
            colors=color,
            fill_mode=solid,
        )
    if typ == gt.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size], colors=color, fill_mode=solid)
    if typ == gt.mjGEOM_CAPSULE:
        # Rerun's capsule runs from z = 0 to z = length; MuJoCo's is centred: shift by half
        return rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            translations=[[0.0, 0.0, -size[1]]],
            colors=color,
            fill_mode=solid,
        )
    if typ == gt.mjGEOM_CYLINDER:
        return rr.Cylinders3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            centers=[[0.0, 0.0, 0.0]],
            colors=color,
            fill_mode=solid,
        )
    return None
