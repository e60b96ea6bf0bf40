"""Robots as data: a :class:`RobotSpec` names everything the code needs of an arm and its cell.

A robot is an MJCF pair — the simulation (``cell_mjcf``: arm, tool, table, tray, boxes, one suction
weld per box) and the IK model (``arm_mjcf``: the arm and the static obstacles only, so that its
``qpos`` is exactly the arm's joints) — and a JSON spec that names the joints, actuators, TCP site,
tool body, suction cup, the arm geoms that can reach the table, the obstacles, the home keyframe,
the joint speeds and the controller thresholds that belong to the arm.
:class:`~teleop.sim.cell.Cell`, :class:`~teleop.sim.arm_model.ArmModel`, the controller, the box
obstacles and the held box read these names from the spec, so a new arm is two MJCF files and a
JSON file, and no code.

The built-in robots are the ``*.json`` specs in the models folder (``models/`` of the repository,
the package data ``teleop.models``): :func:`robot_names` lists them, :func:`load_robot` opens one by
name or any spec by path (``--robot NAME|SPEC.json``). The MJCF paths of a spec are relative to
the spec's own folder. The spec format (every key but the first five has a default)::

    {"name": "ur5e", "cell_mjcf": "ur5e_cell.xml", "arm_mjcf": "ur5e_scene.xml",
     "joints": ["shoulder_pan", ...], "actuators": ["ur5e_a1", ...],
     "tcp_site": "tcp", "tool_body": "tool", "cup_geom": "suction_cup",
     "moving_geoms": [...], "obstacle_geoms": ["floor", "table_top", ...],
     "home_key": "home", "speed_numeric": "ur5e_max_joint_speed"  (or "max_joint_speed_rps": [...]),
     "posture_cost": 0.0, "jog": {"singularity_decelerate_cond": 30.0, ...},
     "boxes": ["box_small", "box_medium", "box_large"], "tray_site": "tray_centre",
     "description": "..."}

This module imports no MuJoCo: the command line resolves ``--robot`` with it while it builds its
parser.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from glove.validation import loads_json, read_regular_file
from teleop.errors import ModelError

__all__ = [
    "DEFAULT_ROBOT",
    "JOG_KEYS",
    "RobotSpec",
    "RobotSpecError",
    "load_robot",
    "models_dir",
    "robot_names",
]

DEFAULT_ROBOT = "irb140"
"""The robot of every command and class when none is named: the paper's ABB IRB 140-like arm."""

JOG_KEYS = (
    "singularity_decelerate_cond",
    "singularity_halt_cond",
    "joint_speed_fraction",
    "fence_lower_m",
    "fence_upper_m",
)
"""The :class:`~teleop.control.config.JogConfig` fields a spec's ``jog`` may set: properties of the
arm (its Jacobian's conditioning, its speeds) and of its cell (the fence), not of the operator."""

_BOXES = ("box_small", "box_medium", "box_large")
_OBSTACLES = (
    "floor",
    "table_top",
    "tray_floor",
    "tray_rim_xp",
    "tray_rim_xn",
    "tray_rim_yp",
    "tray_rim_yn",
)


class RobotSpecError(ModelError):
    """A robot spec is missing, unreadable or malformed; the message names the file and field."""


def models_dir() -> Path:
    """The MJCF and robot-spec folder (``models/``, installed as ``teleop.models``)."""
    return Path(str(resources.files("teleop.models")))


@dataclass(frozen=True)
class RobotSpec:
    """One arm with its suction tool in the cell, as data (see the module docstring).

    Attributes:
        name: the robot's name (``--robot NAME``, the reports, the goldens).
        cell_mjcf: the simulation's MJCF file.
        arm_mjcf: the IK model's MJCF file (arm and static obstacles; ``nq = nv`` = the joints).
        joints: the arm's joint names, base to tool: their number is the arm's.
        actuators: one position actuator per joint, in the same order.
        tcp_site: the TCP site (the suction cup's face; z out of the tool).
        tool_body: the body the suction welds a box to.
        cup_geom: the suction cup's geom.
        moving_geoms: the arm geoms that can approach the table, tray or floor (and the boxes).
        obstacle_geoms: the static geoms the arm keeps clear of.
        home_key: the keyframe the cell starts at.
        speed_numeric: a ``<numeric>`` of the MJCF with the joints' maximum speeds [rad/s], or
            None when ``max_joint_speed_rps`` gives them.
        max_joint_speed_rps: the joints' maximum speeds [rad/s], or None (from ``speed_numeric``).
        posture_cost: > 0 for a redundant arm: a posture task towards home in the IK's null space.
        jog: :data:`JOG_KEYS` values of the controller for this arm, as (key, value) pairs.
        boxes: the box bodies of the cell (each with a ``NAME_geom`` and a ``suction_NAME`` weld).
        tray_site: the site at the centre of the tray's floor.
        description: one line for ``--help`` and the reports.
        source: where the spec was read from.
    """

    name: str
    cell_mjcf: Path
    arm_mjcf: Path
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    tcp_site: str = "tcp"
    tool_body: str = "tool"
    cup_geom: str = "suction_cup"
    moving_geoms: tuple[str, ...] = ()
    obstacle_geoms: tuple[str, ...] = _OBSTACLES
    home_key: str = "home"
    speed_numeric: str | None = None
    max_joint_speed_rps: tuple[float, ...] | None = None
    posture_cost: float = 0.0
    jog: tuple[tuple[str, Any], ...] = ()
    boxes: tuple[str, ...] = _BOXES
    tray_site: str = "tray_centre"
    description: str = ""
    source: str = field(default="", compare=False)

    @property
    def n_joints(self) -> int:
        """The arm's number of joints."""
        return len(self.joints)

    @property
    def redundant(self) -> bool:
        """More joints than the six of a TCP pose."""
        return len(self.joints) > 6

    def jog_overrides(self) -> dict[str, Any]:
        """The spec's ``jog`` values, by JogConfig field."""
        return dict(self.jog)

    @classmethod
    def from_dict(cls, d: Any, *, where: str, base: Path | None = None) -> RobotSpec:
        """A spec from its JSON object; MJCF paths relative to ``base``.

        Raises:
            RobotSpecError: a missing or malformed field, named with ``where``.
        """

        def fail(what: str) -> RobotSpecError:
            return RobotSpecError(f"{where}: {what}")

        if not isinstance(d, dict):
            raise fail(f"expected a JSON object, got {type(d).__name__}")
        known = {f for f in cls.__dataclass_fields__ if f != "source"}
        unknown = sorted(set(d) - known)
        if unknown:
            raise fail(f"unknown field {unknown[0]!r}; expected some of {', '.join(sorted(known))}")
        for key in ("name", "cell_mjcf", "arm_mjcf", "joints", "actuators"):
            if key not in d:
                raise fail(f"missing field {key!r}")

        def text(key: str, default: str | None = None) -> str:
            v = d.get(key, default)
            if not isinstance(v, str) or not v or not v.isprintable():
                raise fail(f"field {key!r}: expected a non-empty printable string, got {v!r}")
            return v

        def names(key: str, default: tuple[str, ...] | None = None) -> tuple[str, ...]:
            v = d.get(key, default)
            if (
                not isinstance(v, (list, tuple))
                or not v
                or not all(isinstance(s, str) and s and s.isprintable() for s in v)
            ):
                raise fail(f"field {key!r}: expected a non-empty list of names, got {v!r}")
            if len(set(v)) != len(v):
                raise fail(f"field {key!r}: a name is listed twice in {list(v)}")
            return tuple(v)

        def number(key: str, v: Any, lo: float = 0.0, hi: float = 1e6) -> float:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise fail(f"field {key!r}: expected a number, got {v!r}")
            x = float(v)
            if not (math.isfinite(x) and lo <= x <= hi):
                raise fail(f"field {key!r}: expected a number in [{lo:g}, {hi:g}], got {v!r}")
            return x

        joints = names("joints")
        if not 1 <= len(joints) <= 16:
            raise fail(f"field 'joints': expected 1 to 16 joints, got {len(joints)}")
        actuators = names("actuators")
        if len(actuators) != len(joints):
            raise fail(
                f"field 'actuators': expected one per joint ({len(joints)}), got {len(actuators)}"
            )
        speeds: tuple[float, ...] | None = None
        if d.get("max_joint_speed_rps") is not None:
            raw = d["max_joint_speed_rps"]
            if not isinstance(raw, list) or len(raw) != len(joints):
                raise fail(
                    f"field 'max_joint_speed_rps': expected {len(joints)} speeds [rad/s], "
                    f"got {raw!r}"
                )
            speeds = tuple(number("max_joint_speed_rps", v, 1e-3, 100.0) for v in raw)
        numeric = d.get("speed_numeric")
        if numeric is not None:
            numeric = text("speed_numeric")
        if (numeric is None) == (speeds is None):
            raise fail("expected exactly one of 'speed_numeric' and 'max_joint_speed_rps'")
        jog = d.get("jog", {})
        if not isinstance(jog, dict):
            raise fail(f"field 'jog': expected an object, got {jog!r}")
        pairs: list[tuple[str, Any]] = []
        for k, v in sorted(jog.items()):
            if k not in JOG_KEYS:
                raise fail(
                    f"field 'jog': unknown key {k!r}; expected some of {', '.join(JOG_KEYS)}"
                )
            if k.startswith("fence_"):
                if not isinstance(v, list) or len(v) != 3:
                    raise fail(f"field 'jog.{k}': expected 3 numbers [m], got {v!r}")
                pairs.append((k, tuple(number(f"jog.{k}", x, -10.0, 10.0) for x in v)))
            else:
                pairs.append((k, number(f"jog.{k}", v, 1e-3, 1e6)))
        base = base or models_dir()

        def path(key: str) -> Path:
            p = Path(text(key))
            return p if p.is_absolute() else base / p

        description = d.get("description", "")
        if not isinstance(description, str) or not description.isprintable():
            raise fail(f"field 'description': expected a printable string, got {description!r}")
        return cls(
            name=text("name"),
            cell_mjcf=path("cell_mjcf"),
            arm_mjcf=path("arm_mjcf"),
            joints=joints,
            actuators=actuators,
            tcp_site=text("tcp_site", "tcp"),
            tool_body=text("tool_body", "tool"),
            cup_geom=text("cup_geom", "suction_cup"),
            moving_geoms=names("moving_geoms"),
            obstacle_geoms=names("obstacle_geoms", _OBSTACLES),
            home_key=text("home_key", "home"),
            speed_numeric=numeric,
            max_joint_speed_rps=speeds,
            posture_cost=number("posture_cost", d.get("posture_cost", 0.0), 0.0, 1e3),
            jog=tuple(pairs),
            boxes=names("boxes", _BOXES),
            tray_site=text("tray_site", "tray_centre"),
            description=description,
            source=where,
        )

    @classmethod
    def from_file(cls, path: str | Path) -> RobotSpec:
        """Read a spec file (JSON); its MJCF paths are relative to its folder.

        Raises:
            RobotSpecError: the file is missing, not UTF-8 JSON, or a field is malformed.
        """
        p = Path(path)
        if not p.is_file():
            raise RobotSpecError(f"robot spec {p}: not found (expected a JSON file)")
        where = f"robot spec {p}"
        raw = read_regular_file(p, where, RobotSpecError, max_bytes=2**24)
        if len(raw) > 1_000_000:
            raise RobotSpecError(f"{where}: larger than 1 MB, not a robot spec")
        # huge integers, 1e400, NaN, deep nesting and lone surrogates: one error naming the file
        # (NaN is left to from_dict, which names the field)
        d = loads_json(
            raw, where, RobotSpecError, refusal="not valid UTF-8 JSON", constants_ok=True
        )
        return cls.from_dict(d, where=f"robot spec {p}", base=p.parent)


def robot_names() -> tuple[str, ...]:
    """The built-in robots (the specs in :func:`models_dir`), sorted, the default first."""
    names = sorted(p.stem for p in models_dir().glob("*.json"))
    return tuple(sorted(names, key=lambda n: (n != DEFAULT_ROBOT, n)))


_CACHE: dict[str, RobotSpec] = {}


def load_robot(robot: str | Path | RobotSpec | None = None) -> RobotSpec:
    """The robot named ``robot`` (a built-in name, or the path of a spec file), or the default.

    Raises:
        RobotSpecError: an unknown name (the built-in ones are listed) or a bad spec file.
    """
    if isinstance(robot, RobotSpec):
        return robot
    if robot is None:
        robot = DEFAULT_ROBOT
    text = str(robot)
    looks_like_path = isinstance(robot, Path) or text.endswith(".json") or "/" in text
    if looks_like_path:
        return RobotSpec.from_file(text)
    if text not in _CACHE:
        p = models_dir() / f"{text}.json"
        if not p.is_file():
            raise RobotSpecError(
                f"unknown robot {text!r}; expected one of {', '.join(robot_names())} "
                "or the path of a robot spec (SPEC.json)"
            )
        _CACHE[text] = RobotSpec.from_file(p)
    return _CACHE[text]
