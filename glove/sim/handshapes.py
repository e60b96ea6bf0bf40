"""The hand-shape library: static hand shapes (joint angles per glove channel) and a rest pose.

A library is data: two or more named shapes and a rest pose, read by :func:`load_library` from the
shipped file ``glove/sim/data/handshapes.json`` (the default) or a user's file of the same format
(:mod:`glove.sim.handshape_file`, with :class:`HandShape`). Every simulator path
(``SyntheticUser``, ``simulate_session``, ``LiveGlove``) checks gesture names against the library
in use.

The shipped library holds the paper's thirty shapes: G1–G10 its Table I gestures, G11–G30 the
twenty more of its Fig. 6 (Test 4); the experiments name those sets
(:mod:`spotting.experiments.paper_tests`). The paper's pictures are not available, so the shapes are
designed from finger building blocks (straight, fist-flexed, hooked, bent at the knuckle, curved,
pinching) within the joint ranges of :mod:`glove.layout`. G7 (an L shape) lies on the way from G5
(open hand) to G6 (fist) when the middle, ring and little fingers close before the thumb and index,
as in the paper's Fig. 2.
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import overload

import numpy as np

from glove.errors import GloveValueError
from glove.layout import N_SENSORS
from glove.sim.handshape_file import (
    MIN_SHAPES,
    NAME_PATTERN,
    REST_NAME,
    SHIPPED_PATH,
    HandShape,
    check_shape_name,
    parse_document,
    read_document,
    shipped_document,
)

__all__ = [
    "MIN_SHAPES",
    "NAME_PATTERN",
    "REST_NAME",
    "SHIPPED_PATH",
    "HandShape",
    "HandShapeLibrary",
    "check_shape_name",
    "library_from_doc",
    "library_matrix",
    "load_library",
    "nearest_shapes",
    "pairwise_distances_deg",
    "parse_library",
    "read_library",
    "rest_pose",
    "shape",
]


@dataclass(frozen=True, eq=False)
class HandShapeLibrary(Sequence[HandShape]):
    """A library of hand shapes: a sequence of :class:`HandShape` (file order) and a rest pose.

    Attributes:
        shapes: the gesture shapes, at least :data:`MIN_SHAPES`, unique valid names
            (:func:`check_shape_name`).
        rest: the relaxed hand between gestures (named ``"rest"``).
        name: a short name for messages and metadata (the file's ``name`` field, else its stem).
        source: where it was read from (``glove/sim/data/handshapes.json`` for the shipped one).
    """

    shapes: tuple[HandShape, ...]
    rest: HandShape
    name: str = "custom"
    source: str = ""
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        where = f"hand-shape library {self.source or self.name}"
        shapes = tuple(self.shapes)
        if len(shapes) < MIN_SHAPES or not all(isinstance(s, HandShape) for s in shapes):
            raise GloveValueError(f"{where}: expected at least {MIN_SHAPES} HandShape(s)")
        names = [check_shape_name(s.name, where) for s in shapes]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise GloveValueError(f"{where}: duplicate shape names {dupes}")
        if not isinstance(self.rest, HandShape) or self.rest.name != REST_NAME:
            raise GloveValueError(f"{where}: the rest pose must be a HandShape named {REST_NAME!r}")
        object.__setattr__(self, "shapes", shapes)
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})

    # -- a sequence of shapes ---------------------------------------------------------------------
    @overload
    def __getitem__(self, i: int) -> HandShape: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[HandShape, ...]: ...
    def __getitem__(self, i: int | slice) -> HandShape | tuple[HandShape, ...]:
        return self.shapes[i]

    def __len__(self) -> int:
        return len(self.shapes)

    def __contains__(self, name: object) -> bool:
        """Whether ``name`` is one of the library's gesture names (``"rest"`` is not)."""
        return isinstance(name, str) and name in self._index

    # -- names ------------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """The gesture names, in library order (the class names of its recordings)."""
        return tuple(self._index)

    def index_of(self, name: str) -> int:
        """The position of gesture ``name`` in the library (its class index).

        Raises:
            GloveValueError: an unknown name (see :meth:`check_names`).
        """
        self.check_names([name])
        return self._index[name]

    def describe_names(self) -> str:
        """The names for a message: ``G1..G30`` for a run of G-numbers, else the list."""
        n = self.names
        if n == tuple(f"G{i}" for i in range(1, len(n) + 1)):
            return f"G1..G{len(n)}"
        return ", ".join(n)

    def check_names(self, names: Sequence[str | None], where: str = "") -> tuple[str | None, ...]:
        """``names`` if every one (``None`` = rest) is a gesture of this library.

        Raises:
            GloveValueError: naming the unknown ones, the library and its names.
        """
        names = tuple(names)
        bad = [g for g in names if g is not None and g not in self._index]
        if bad:
            prefix = f"{where}: " if where else ""
            raise GloveValueError(
                f"{prefix}unknown gesture(s) {bad} for hand-shape library {self.name!r}; "
                f"expected one of {self.describe_names()} (or None for rest)"
            )
        return names

    def shape(self, name: str) -> HandShape:
        """The shape called ``name`` (a gesture name or ``"rest"``).

        Raises:
            KeyError: naming the valid names.
        """
        if name == REST_NAME:
            return self.rest
        i = self._index.get(name) if isinstance(name, str) else None
        if i is None:
            raise KeyError(
                f"unknown hand shape {name!r}; valid names: {self.describe_names()} and "
                f"{REST_NAME!r}"
            )
        return self.shapes[i]

    # -- identity ---------------------------------------------------------------------------------
    @functools.cached_property
    def digest(self) -> str:
        """A short hash of the shapes' names and angles and the rest pose (not of descriptions or
        the file's layout): two libraries with the same digest simulate the same hands."""
        h = hashlib.sha256()
        for s in (*self.shapes, self.rest):
            h.update(s.name.encode("utf-8") + b"\0")
            h.update(np.ascontiguousarray(s.angles_deg, dtype="<f8").tobytes())
        return h.hexdigest()[:16]

    @property
    def is_shipped(self) -> bool:
        """Whether this library simulates the same hands as the shipped one (the paper's)."""
        return self.digest == load_library().digest

    def describe(self) -> dict:
        """A JSON-serialisable identity: name, source, digest and gesture names."""
        return {
            "name": self.name,
            "source": self.source,
            "digest": self.digest,
            "gestures": list(self.names),
        }


def library_from_doc(doc: object, where: str = "hand-shape library") -> HandShapeLibrary:
    """A library from a document of the file format (:func:`~glove.sim.handshape_file.
    parse_document`), its ``source`` ``where``.

    Raises:
        GloveValueError: naming ``where`` and the field (a wrong format or version, fewer than
            :data:`MIN_SHAPES` shapes, a bad or duplicate name, a missing channel, an angle out of
            the joint ranges).
    """
    try:
        shapes, rest, name = parse_document(doc, where)
        return HandShapeLibrary(shapes, rest, name, where)
    except GloveValueError as exc:  # a shape's own check ("hand shape 'G7': ..."): name the file
        msg = str(exc)
        raise GloveValueError(msg if where in msg else f"{where}: {msg}") from None


def parse_library(
    doc: object, where: str = "hand-shape library"
) -> tuple[tuple[HandShape, ...], HandShape]:
    """Validate a library document: (the shapes in file order, the rest pose)."""
    shapes, rest, _name = parse_document(doc, where)
    return shapes, rest


def read_library(path: str | os.PathLike) -> HandShapeLibrary:
    """A user's library from a JSON file of the shipped file's format.

    Raises:
        GloveValueError: the file cannot be read, is not JSON, or is not a valid library (the
            message names the file and the field).
    """
    return library_from_doc(read_document(path), str(path))


@functools.cache
def _shipped() -> HandShapeLibrary:
    shapes, rest, _name = parse_document(shipped_document(), SHIPPED_PATH)
    return HandShapeLibrary(shapes, rest, "shipped", SHIPPED_PATH)


def load_library(path: str | os.PathLike | HandShapeLibrary | None = None) -> HandShapeLibrary:
    """The shipped library (``path`` ``None``: the paper's thirty shapes G1–G30, in order), or the
    one in the JSON file ``path`` (:func:`read_library`); a library is returned as it is.

    Raises:
        GloveValueError: the file cannot be read or is not a valid library (naming the file and
            the field).
    """
    if path is None:
        return _shipped()
    if isinstance(path, HandShapeLibrary):
        return path
    return read_library(path)


def rest_pose() -> HandShape:
    """The relaxed hand between gestures of the shipped library (not a gesture)."""
    return load_library().rest


def shape(name: str) -> HandShape:
    """The shipped shape called ``name`` (``"G1"``…``"G30"`` or ``"rest"``).

    Raises:
        KeyError: naming the valid names.
    """
    return load_library().shape(name)


def library_matrix(shapes: Sequence[HandShape] | None = None) -> np.ndarray:
    """(K, 22) angles of ``shapes`` (the shipped library when ``None``)."""
    shapes = load_library() if shapes is None else shapes
    return np.stack([s.angles_deg for s in shapes])


def pairwise_distances_deg(shapes: Sequence[HandShape] | None = None) -> np.ndarray:
    """(K, K) Euclidean distances between shapes over the 22 channels [deg]."""
    m = library_matrix(shapes)
    return np.sqrt(((m[:, None, :] - m[None, :, :]) ** 2).sum(-1))


def nearest_shapes(
    angles_deg: np.ndarray, shapes: Sequence[HandShape] | None = None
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
