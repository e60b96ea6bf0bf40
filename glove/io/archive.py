"""Versioned ``.npz`` archives: the one reader and writer behind every ``.npz`` format.

A format is an :class:`ArchiveSpec`: its name, its integer version, its required and optional
members and where its header lives (:class:`HeaderStyle`). :func:`read_archive` loads a file with
``np.load(..., allow_pickle=False)`` and checks the header and the member names; every failure, from
a missing file to a corrupt deflate stream, becomes one exception of the caller's class naming the
file and what was expected. :func:`write_archive` writes the header and the members atomically
(:func:`glove.atomic.atomic_write`). What the members must hold (dtypes, shapes, meaning) stays with
the format's own module.
"""

from __future__ import annotations

import enum
import hashlib
import json
import logging
import os
import re
import struct
import tokenize
import zipfile
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from glove.atomic import atomic_write
from glove.validation import DIGEST_FIELD, check_regular_file, loads_json

logger = logging.getLogger(__name__)

HEADER_MEMBER = "header"

FORMAT_MEMBER = "format"
VERSION_MEMBER = "version"

# Everything np.load and the zip, deflate and .npy-header parsers raise on a damaged file (found by
# flipping and cutting bytes of valid files, tests/glove/io/test_archive.py). SyntaxError and
# RecursionError and tokenize.TokenError come from the .npy header, which NumPy tokenises and
# parses as a Python literal.
_READ_ERRORS = (
    OSError,
    EOFError,
    ValueError,
    KeyError,
    IndexError,
    TypeError,
    OverflowError,
    MemoryError,
    SyntaxError,
    RecursionError,
    NotImplementedError,
    RuntimeError,
    UnicodeError,
    struct.error,
    tokenize.TokenError,
    zlib.error,
    zipfile.BadZipFile,
)


class HeaderStyle(enum.Enum):
    """Where an archive keeps its format name and version."""

    JSON = "json"
    """A ``header`` member: UTF-8 JSON bytes (uint8), an object with ``format`` and ``version``."""
    SCALARS = "scalars"
    """Two 0-d members, ``format`` (str) and ``version`` (integer); no other header fields."""


@dataclass(frozen=True)
class ArchiveSpec:
    """One ``.npz`` format.

    Attributes:
        name: the ``format`` the header must carry (``"glove-teleop-recording"``).
        version: the one version this build reads and writes.
        noun: what the file is, for messages (``"recording"``: "no such recording file").
        required: members every file holds (the header members are implied).
        optional: members a file may hold; any other member is refused.
        compressed: write with ``np.savez_compressed`` (else ``np.savez``).
        header: where the format name and version live.
        max_bytes: the largest total uncompressed size of the members (1 GiB: 70 hours of a
            recording with raw counts); a larger archive (a zip bomb) is refused before anything
            is decompressed.
        digest: write a SHA-256 content digest in the JSON header and check it on reading (a file
            without one, written before digests, loads with a warning).
    """

    name: str
    version: int
    noun: str
    required: tuple[str, ...]
    optional: tuple[str, ...] = ()
    compressed: bool = True
    header: HeaderStyle = HeaderStyle.JSON
    max_bytes: int = 2**30
    digest: bool = True

    @property
    def header_members(self) -> tuple[str, ...]:
        if self.header is HeaderStyle.JSON:
            return (HEADER_MEMBER,)
        return (FORMAT_MEMBER, VERSION_MEMBER)


@dataclass(frozen=True, eq=False)
class Archive:
    """A file read by :func:`read_archive`: its header and its members (header members excluded).

    Attributes:
        where: the file, as messages name it.
        header: the JSON header object (for ``HeaderStyle.SCALARS``: ``format`` and ``version``).
        arrays: the members by name.
        spec: the format it was read as.
        error: the exception class of the caller's format.
    """

    where: str
    header: dict[str, Any]
    arrays: dict[str, np.ndarray]
    spec: ArchiveSpec
    error: type[Exception]

    def fail(self, what: str) -> NoReturn:
        """Raise the format's error as ``"<file>: <what>"``."""
        raise self.error(f"{self.where}: {what}")

    def require(self, *names: str) -> None:
        """Refuse the file unless it holds ``names`` (members the header makes required)."""
        missing = [n for n in names if n not in self.arrays]
        if missing:
            self.fail(_missing(missing, self.spec))


def _missing(names: list[str], spec: ArchiveSpec) -> str:
    s = "" if len(names) == 1 else "s"
    return f"missing array{s} {', '.join(map(repr, names))}; not a {spec.name} file?"


def _sniff(magic: bytes) -> str | None:
    """Why a file that does not start like a zip archive is not one (``None``: it may be a zip)."""
    if magic.startswith(b"PK"):
        return None
    if not magic:
        return "an empty file"
    if magic[:1] == b"\x80":
        return "a pickle, which is refused"
    if magic == b"\x93NUMPY":
        return "a single .npy array"
    return "not a zip archive"


def read_npz(
    path: str | os.PathLike,
    error: type[Exception],
    *,
    noun: str,
    max_bytes: int,
    unreadable: str | None = None,
) -> dict[str, np.ndarray]:
    """Every member of the ``.npz`` file ``path``, safely: a regular file (a FIFO would block), a
    zip archive whose members declare at most ``max_bytes`` uncompressed (checked before anything
    is inflated), no pickle, every member a ``.npy`` array. Any problem is
    ``error("<path>: <what>")``; ``noun`` names the file in messages (``"episode"``), and
    ``unreadable`` the phrase of a damaged file (default ``"not a readable .npz <noun>"``).
    :func:`read_archive` reads through it; a format with its own header scheme may too.
    """
    path = Path(path)
    where = str(path)

    def fail(what: str) -> NoReturn:
        raise error(f"{where}: {what}")

    if not path.exists():
        fail(f"no such {noun} file")
    if path.is_dir():
        fail(f"is a folder, expected a {noun} file (.npz)")
    check_regular_file(path, where, error)
    unreadable = unreadable or f"not a readable .npz {noun}"
    try:
        with open(path, "rb") as f:
            why = _sniff(f.read(6))
    except OSError as exc:
        fail(f"cannot be read ({exc})")
    if why is not None:
        fail(f"{unreadable} ({why})")
    _check_sizes(path, noun, max_bytes, unreadable, fail)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except ValueError as exc:
        if "pickle" in str(exc).lower():
            fail("holds a pickled (object) payload, which is refused")
        fail(f"{unreadable} ({_short(exc)})")
    except _READ_ERRORS as exc:
        fail(f"{unreadable} ({_short(exc)})")
    for k, v in arrays.items():
        if not isinstance(v, np.ndarray):  # np.load hands members not named *.npy back as bytes
            fail(f"{unreadable} (member {k!r} is not a .npy array)")
        if v.dtype.kind == "U" and not _valid_code_points(v):
            fail(f"{unreadable} (member {k!r} holds characters beyond U+10FFFF)")
    return arrays


def read_archive(path: str | os.PathLike, spec: ArchiveSpec, error: type[Exception]) -> Archive:
    """Read ``path`` as ``spec``; every problem raises ``error("<path>: <what was expected>")``.

    Checks, in order: the file exists and is a file; it is a zip archive; every member loads without
    pickle; the header names ``spec.name`` and holds exactly the integer ``spec.version`` (``true``,
    ``1.0`` and ``"1"`` are refused); every required member is present and no unknown one is.
    """
    path = Path(path)
    where = str(path)

    def fail(what: str) -> NoReturn:
        raise error(f"{where}: {what}")

    arrays = read_npz(path, error, noun=spec.noun, max_bytes=spec.max_bytes)
    header = _read_header(arrays, spec, fail, where, error)
    known = set(spec.header_members) | set(spec.required) | set(spec.optional)
    missing = [k for k in spec.required if k not in arrays]
    if missing:
        fail(_missing(missing, spec))
    unknown = sorted(k for k in arrays if k not in known)
    if unknown:
        s = "" if len(unknown) == 1 else "s"
        fail(
            f"unexpected array{s} {', '.join(map(repr, unknown))}; "
            f"a {spec.name} version {spec.version} file holds only {', '.join(sorted(known))}"
        )
    for k in spec.header_members:
        del arrays[k]
    if spec.digest and spec.header is HeaderStyle.JSON:
        _check_digest(header, arrays, spec, where, fail)
    return Archive(where, header, arrays, spec, error)


_HEX64 = re.compile(r"[0-9a-f]{64}")


def content_digest(fields: Mapping[str, Any], arrays: Mapping[str, Any]) -> str:
    """The SHA-256 of a file's content: its header fields (but the digest itself) as canonical
    JSON, then every member's name, dtype, shape and bytes, by name. A value changed anywhere
    after writing (a flipped byte under a recomputed CRC, an edited header) changes it."""
    h = hashlib.sha256()
    plain = json.loads(json.dumps({k: v for k, v in fields.items() if k != DIGEST_FIELD}))
    h.update(json.dumps(plain, sort_keys=True, separators=(",", ":")).encode("utf-8"))
    for name in sorted(arrays):
        a = np.asarray(arrays[name])
        h.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _check_digest(
    header: dict[str, Any],
    arrays: dict[str, np.ndarray],
    spec: ArchiveSpec,
    where: str,
    fail: Callable[[str], NoReturn],
) -> None:
    want = header.get(DIGEST_FIELD)
    if want is None:
        logger.warning(
            "%s: no content digest (a %s written before digests); loaded unchecked",
            where,
            spec.noun,
        )
        return
    if not isinstance(want, str) or not _HEX64.fullmatch(want):
        fail(f"header {DIGEST_FIELD} is {want!r:.80}, expected 64 lowercase hex digits")
    got = content_digest(header, arrays)
    if got != want:
        fail(
            f"content does not match its SHA-256 digest (header {want[:16]}..., content "
            f"{got[:16]}...): the file was changed after it was written"
        )


# More members than any format has is a damaged (or hostile) archive.
_MAX_MEMBERS = 256


def _check_sizes(
    path: Path, noun: str, max_bytes: int, unreadable: str, fail: Callable[[str], NoReturn]
) -> None:
    """Refuse an archive whose members declare more than ``max_bytes`` uncompressed, before
    decompressing any (zipfile never inflates a member past its declared size)."""
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except _READ_ERRORS as exc:
        fail(f"{unreadable} ({_short(exc)})")
    if len(infos) > _MAX_MEMBERS:
        fail(f"{unreadable} ({len(infos)} members, expected at most {_MAX_MEMBERS})")
    total = sum(i.file_size for i in infos)
    if total > max_bytes:
        fail(
            f"members would decompress to {total} bytes, expected at most {max_bytes} "
            f"(a {noun} file is never that large; refused before decompressing)"
        )


def _valid_code_points(a: np.ndarray) -> bool:
    """Whether a str array's UCS-4 code units are all Unicode (NumPy would fail on reading one)."""
    units = np.dtype(np.uint32).newbyteorder(a.dtype.byteorder)
    return bool(np.all(np.frombuffer(np.ascontiguousarray(a).tobytes(), units) <= 0x10FFFF))


def _short(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def _read_header(
    arrays: dict[str, np.ndarray],
    spec: ArchiveSpec,
    fail: Callable[[str], NoReturn],
    where: str,
    error: type[Exception],
) -> dict[str, Any]:
    if spec.header is HeaderStyle.JSON:
        if HEADER_MEMBER not in arrays:
            fail(_missing([HEADER_MEMBER], spec))
        raw = arrays[HEADER_MEMBER]
        if raw.dtype != np.uint8 or raw.ndim != 1:
            fail(f"header must be UTF-8 JSON bytes (1-D uint8), got {raw.dtype} {raw.shape}")
        header = loads_json(raw.tobytes(), where, error, refusal="header is not UTF-8 JSON")
        if not isinstance(header, dict):
            fail(
                f"header is a JSON {type(header).__name__}, expected an object naming {spec.name!r}"
            )
        name, version = header.get(FORMAT_MEMBER), header.get(VERSION_MEMBER)
        if name != spec.name:
            fail(f"header format is {name!r:.80}, expected {spec.name!r}")
    else:
        for k in (FORMAT_MEMBER, VERSION_MEMBER):
            if k not in arrays or arrays[k].ndim != 0:
                fail(f"member {k!r} missing or not a scalar; expected format {spec.name!r}")
        fmt, ver = arrays[FORMAT_MEMBER], arrays[VERSION_MEMBER]
        name = fmt.item()
        if name != spec.name:
            fail(f"member 'format' is {name!r:.80}, expected format {spec.name!r}")
        version = ver.item()
    # bool is an int in Python and 1.0 == 1: only a true integer names a version
    if type(version) is not int:
        fail(
            f"{spec.noun} version {version!r:.40} is not an integer; "
            f"this build reads version {spec.version}"
        )
    if version != spec.version:
        fail(f"unknown {spec.noun} version {version}; this build reads version {spec.version}")
    return header if spec.header is HeaderStyle.JSON else {"format": name, "version": version}


def write_archive(
    path: str | os.PathLike,
    spec: ArchiveSpec,
    arrays: Mapping[str, np.ndarray | np.generic],
    error: type[Exception],
    *,
    header: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``arrays`` (and the header) to ``path`` atomically as ``spec``; returns the path.

    ``header`` holds the format's JSON header fields (``HeaderStyle.JSON`` only); ``format`` and
    ``version`` are put first. Raises ``error`` when the folder is missing or the header is not
    JSON-serialisable.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise error(f"{path}: folder {path.parent} does not exist")
    names = set(arrays)
    known = set(spec.required) | set(spec.optional)
    if not set(spec.required) <= names or not names <= known:
        raise ValueError(
            f"{spec.name}: members {sorted(names)} do not match required {list(spec.required)} "
            f"and optional {list(spec.optional)}"
        )
    members: dict[str, Any] = {}
    if spec.header is HeaderStyle.JSON:
        fields = {FORMAT_MEMBER: spec.name, VERSION_MEMBER: spec.version}
        for k, v in (header or {}).items():
            if k in fields and v != fields[k]:
                raise ValueError(f"{spec.name}: header {k} {v!r} contradicts the spec")
            fields[k] = v
        try:
            if spec.digest:
                fields[DIGEST_FIELD] = content_digest(fields, arrays)
            text = json.dumps(fields, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise error(f"{path}: {spec.noun} header is not JSON-serialisable ({exc})") from None
        members[HEADER_MEMBER] = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    else:
        if header:
            raise ValueError(f"{spec.name}: a scalar-header format has no header fields")
        members[FORMAT_MEMBER] = np.str_(spec.name)
        members[VERSION_MEMBER] = np.int64(spec.version)
    members.update(arrays)
    # looked up at call time, so a test can make the write fail midway
    save = np.savez_compressed if spec.compressed else np.savez
    with atomic_write(path) as f:
        save(f, **members)
    return path
