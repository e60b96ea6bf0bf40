"""The hand-shape library: 30 static hand shapes (joint angles per glove channel) and a rest pose.

G1–G10 are the paper's Table I gestures, G11–G30 the twenty more of its Fig. 6 (Test 4). The paper's
pictures are not available, so the shapes are designed here from finger building blocks (straight,
fist-flexed, hooked, bent at the knuckle, curved, pinching) within the joint ranges of
:mod:`glove.layout`. G7 (an L shape) lies on the way from G5 (open hand) to G6 (fist) when the
middle, ring and little fingers close before the thumb and index, as in the paper's Fig. 2.

The shapes ship as package data (``glove/sim/data/handshapes.json``), one object per shape with its
name, one-line description and angles keyed by channel name.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from glove.errors import GloveValueError
from glove.layout import CHANNEL_NAMES, N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG

LIBRARY_FORMAT = "glove-teleop-handshapes"
LIBRARY_VERSION = 1
N_SHAPES = 30

PAPER_GESTURES: tuple[str, ...] = tuple(f"G{i}" for i in range(1, 11))
"""The ten gestures of the paper's Table I (Tests 1–3)."""
TEST4_GESTURES: tuple[str, ...] = tuple(f"G{i}" for i in range(1, N_SHAPES + 1))
"""The thirty gestures of the paper's Test 4 (Table I's ten and Fig. 6's twenty)."""
REST_NAME = "rest"
"""Name of the rest pose; it is not a gesture and not in :func:`load_library`."""


@dataclass(frozen=True, eq=False)
class HandShape:
    """One static hand shape.

    Attributes:
        name: ``"G1"`` … ``"G30"`` (or ``"rest"``).
        description: one line saying what the hand does.
        angles_deg: (22,) joint angles [deg] in :mod:`glove.layout` order; read-only.
    """

    name: str
    description: str
    angles_deg: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        a = np.array(self.angles_deg, dtype=np.float64)
        if a.shape != (N_SENSORS,):
            raise GloveValueError(
                f"hand shape {self.name!r}: expected {N_SENSORS} angles, got shape {a.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(a) | (a < RANGE_LO_DEG) | (a > RANGE_HI_DEG))
        if bad.size:
            j = int(bad[0])
            raise GloveValueError(
                f"hand shape {self.name!r}: {CHANNEL_NAMES[j]} = {float(a[j])!r} deg is outside "
                f"the joint range [{RANGE_LO_DEG[j]:g}, {RANGE_HI_DEG[j]:g}] of glove.layout"
            )
        a.setflags(write=False)
        object.__setattr__(self, "angles_deg", a)


def _shape_from_json(obj: object, where: str) -> HandShape:
    if not isinstance(obj, dict) or not isinstance(obj.get("angles_deg"), dict):
        raise GloveValueError(
            f"{where}: expected an object with 'name', 'description' and 'angles_deg'"
        )
    angles = obj["angles_deg"]
    missing = [c for c in CHANNEL_NAMES if c not in angles]
    extra = [c for c in angles if c not in CHANNEL_NAMES]
    if missing or extra:
        raise GloveValueError(
            f"{where}: angles_deg must name each of the {N_SENSORS} channels once; "
            f"missing {missing or 'none'}, unknown {extra or 'none'}"
        )
    try:
        values = [float(angles[c]) for c in CHANNEL_NAMES]
    except (TypeError, ValueError):
        raise GloveValueError(f"{where}: angles_deg values must be numbers") from None
    return HandShape(str(obj.get("name", where)), str(obj.get("description", "")), np.array(values))


def parse_library(
    doc: object, where: str = "hand-shape library"
) -> tuple[tuple[HandShape, ...], HandShape]:
    """Validate a library document (the JSON format of ``glove/sim/data/handshapes.json``).

    Returns:
        (the shapes in file order, the rest pose).
    """
    if not isinstance(doc, dict) or doc.get("format") != LIBRARY_FORMAT:
        raise GloveValueError(f"{where}: expected a JSON object with format {LIBRARY_FORMAT!r}")
    if doc.get("version") != LIBRARY_VERSION:
        raise GloveValueError(
            f"{where}: unknown version {doc.get('version')!r}, expected {LIBRARY_VERSION}"
        )
    shapes_json = doc.get("shapes")
    if not isinstance(shapes_json, list) or not shapes_json:
        raise GloveValueError(f"{where}: 'shapes' must be a non-empty list")
    shapes = tuple(_shape_from_json(s, f"{where}, shapes[{i}]") for i, s in enumerate(shapes_json))
    names = [s.name for s in shapes]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise GloveValueError(f"{where}: duplicate shape names {dupes}")
    rest_json = doc.get("rest")
    if not isinstance(rest_json, dict):
        raise GloveValueError(f"{where}: missing the 'rest' pose")
    rest = _shape_from_json({**rest_json, "name": REST_NAME}, f"{where}, rest")
    return shapes, rest


@functools.cache
def _shipped() -> tuple[tuple[HandShape, ...], HandShape]:
    text = resources.files("glove.sim").joinpath("data/handshapes.json").read_text(encoding="utf-8")
    shapes, rest = parse_library(json.loads(text), "glove/sim/data/handshapes.json")
    if [s.name for s in shapes] != list(TEST4_GESTURES):
        raise GloveValueError(
            "glove/sim/data/handshapes.json: expected shapes "
            f"{TEST4_GESTURES[0]}..{TEST4_GESTURES[-1]} in order"
        )
    return shapes, rest


def load_library() -> tuple[HandShape, ...]:
    """The 30 shapes G1–G30 of the shipped library, in order."""
    return _shipped()[0]


def rest_pose() -> HandShape:
    """The relaxed hand between gestures (not a gesture)."""
    return _shipped()[1]


def shape(name: str) -> HandShape:
    """The shipped shape called ``name`` (``"G1"``…``"G30"`` or ``"rest"``).

    Raises:
        KeyError: naming the valid names.
    """
    if name == REST_NAME:
        return rest_pose()
    for s in load_library():
        if s.name == name:
            return s
    raise KeyError(f"unknown hand shape {name!r}; valid names: G1..G{N_SHAPES} and {REST_NAME!r}")


def library_matrix(shapes: tuple[HandShape, ...] | None = None) -> np.ndarray:
    """(K, 22) angles of ``shapes`` (the shipped library when ``None``)."""
    shapes = load_library() if shapes is None else shapes
    return np.stack([s.angles_deg for s in shapes])


def pairwise_distances_deg(shapes: tuple[HandShape, ...] | None = None) -> np.ndarray:
    """(K, K) Euclidean distances between shapes over the 22 channels [deg]."""
    m = library_matrix(shapes)
    return np.sqrt(((m[:, None, :] - m[None, :, :]) ** 2).sum(-1))


def nearest_shapes(
    angles_deg: np.ndarray, shapes: tuple[HandShape, ...] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The nearest library shape of each posture.

    Args:
        angles_deg: (..., 22) postures [deg].
        shapes: the candidates (the shipped library when ``None``).

    Returns:
        (names (...,) of dtype str, Euclidean distances (...,) [deg]).
    """
    shapes = load_library() if shapes is None else shapes
    a = np.asarray(angles_deg, dtype=np.float64)
    if a.shape[-1:] != (N_SENSORS,):
        raise GloveValueError(
            f"nearest_shapes: expected postures with last axis {N_SENSORS}, got shape {a.shape}"
        )
    m = library_matrix(shapes)
    d = np.sqrt(((a[..., None, :] - m) ** 2).sum(-1))
    k = d.argmin(-1)
    names = np.array([s.name for s in shapes])
    return names[k], np.take_along_axis(d, k[..., None], -1)[..., 0]
