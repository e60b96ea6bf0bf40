"""Hand shapes and their file: :class:`HandShape` (one static shape), the names a shape may have,
and the JSON format of ``glove/sim/data/handshapes.json``, read and validated.

A document is ``{"format": "glove-teleop-handshapes", "version": 1, "name": ..., "rest": {...},
"shapes": [...]}``: the rest pose and at least two shapes, each ``{"name", "description",
"angles_deg": {channel: degrees}}`` with every channel of :mod:`glove.layout` once and the angles
within its joint ranges. Other top-level fields (``note``) are ignored. Every error names the file
and the field. :mod:`glove.sim.handshapes` makes a library of it.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from glove.errors import GloveValueError
from glove.layout import CHANNEL_NAMES, N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG
from glove.validation import loads_json, read_regular_file

__all__ = [
    "LIBRARY_FORMAT",
    "LIBRARY_VERSION",
    "MIN_SHAPES",
    "NAME_PATTERN",
    "REST_NAME",
    "SHIPPED_PATH",
    "HandShape",
    "check_shape_name",
    "parse_document",
    "read_document",
    "shipped_document",
]

LIBRARY_FORMAT = "glove-teleop-handshapes"
LIBRARY_VERSION = 1
MIN_SHAPES = 2
"""A library needs at least two shapes: a spotter tells gestures apart."""
REST_NAME = "rest"
"""Name of the rest pose; it is not a gesture, not a library shape, and no shape may be called it
(in any case)."""
SHIPPED_PATH = "glove/sim/data/handshapes.json"
"""Where the shipped library lives in the source tree (package data of ``glove.sim``)."""
NAME_PATTERN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]{0,31}")
"""A shape name: 1-32 printable ASCII characters, letters, digits, ``_`` and ``-`` (not first), so
that it survives the command line's lists (``G1,G2``; ``G2 on 1.5; G1 0.5``) and file names."""


def check_shape_name(name: object, where: str = "hand shape") -> str:
    """``name`` if it is a valid shape name (:data:`NAME_PATTERN`, not ``rest``).

    Raises:
        GloveValueError: naming ``where`` and what a name may be.
    """
    if not isinstance(name, str) or NAME_PATTERN.fullmatch(name) is None:
        raise GloveValueError(
            f"{where}: shape name {name!r} is not a name of 1-32 letters, digits, '_' or '-' "
            "(not first)"
        )
    if name.lower() == REST_NAME:
        raise GloveValueError(f"{where}: shape name {name!r} is reserved for the rest pose")
    return name


@dataclass(frozen=True, eq=False)
class HandShape:
    """One static hand shape.

    Attributes:
        name: the shape's name in its library (``"G1"`` … ``"G30"`` in the shipped one), or
            ``"rest"``.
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


def parse_document(
    doc: object, where: str = "hand-shape library"
) -> tuple[tuple[HandShape, ...], HandShape, str]:
    """The shapes (file order), the rest pose and the name of a document of the file format
    (the name: its ``name`` field, else the file's stem when ``where`` is a ``.json`` path).

    Raises:
        GloveValueError: naming ``where`` and the field (a wrong format or version, fewer than
            :data:`MIN_SHAPES` shapes, a bad or duplicate name, a missing
            channel, an angle out of the joint ranges).
    """
    if not isinstance(doc, dict) or doc.get("format") != LIBRARY_FORMAT:
        raise GloveValueError(f"{where}: expected a JSON object with format {LIBRARY_FORMAT!r}")
    if doc.get("version") != LIBRARY_VERSION or isinstance(doc.get("version"), bool):
        raise GloveValueError(
            f"{where}: unknown version {doc.get('version')!r}, expected {LIBRARY_VERSION}"
        )
    shapes_json = doc.get("shapes")
    if not isinstance(shapes_json, list) or len(shapes_json) < MIN_SHAPES:
        raise GloveValueError(f"{where}: 'shapes' must be a list of at least {MIN_SHAPES} shapes")
    shapes = []
    for i, s in enumerate(shapes_json):
        at = f"{where}, shapes[{i}]"
        if not isinstance(s, dict) or "name" not in s:
            raise GloveValueError(
                f"{at}: expected an object with 'name', 'description' and 'angles_deg'"
            )
        check_shape_name(s["name"], at)
        shapes.append(_shape_from_json(s, at))
    names = [s.name for s in shapes]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise GloveValueError(f"{where}: duplicate shape names {dupes}")
    rest_json = doc.get("rest")
    if not isinstance(rest_json, dict):
        raise GloveValueError(f"{where}: missing the 'rest' pose")
    rest = _shape_from_json({**rest_json, "name": REST_NAME}, f"{where}, rest")
    name = doc.get("name", None)
    if name is not None and not isinstance(name, str):
        raise GloveValueError(f"{where}: 'name' must be a string, got {name!r}")
    default = Path(where).stem if where.endswith(".json") else "custom"
    return tuple(shapes), rest, name or default


def read_document(path: str | os.PathLike) -> object:
    """The JSON document of a library file (checked by :func:`parse_document`).

    Raises:
        GloveValueError: the file cannot be read or is not JSON (the message names the file).
    """
    path = Path(path)
    where = f"hand-shape library {path}"
    if not path.exists():
        raise GloveValueError(f"{where}: cannot read (No such file or directory)")
    raw = read_regular_file(path, where, GloveValueError, max_bytes=MAX_LIBRARY_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GloveValueError(f"{where}: not UTF-8 text (byte {exc.start}: {exc.reason})") from None
    # huge integers, 1e400, NaN, deep nesting and lone surrogates: one error naming the file
    doc = loads_json(text, where, GloveValueError)
    return doc


MAX_LIBRARY_BYTES = 2**24
"""The largest hand-shape library read (16 MiB: thousands of shapes)."""


def shipped_document() -> object:
    """The JSON document of the shipped library, ``glove/sim/data/handshapes.json``."""
    text = resources.files("glove.sim").joinpath("data/handshapes.json").read_text(encoding="utf-8")
    return json.loads(text)
