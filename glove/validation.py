"""The one validation layer of every file header: safe JSON, typed field readers, safe opening.

Every reader takes ``where`` (the file, as messages name it) and ``error`` (the exception class of
the caller's format) and raises ``error("<where>: <field> ... expected ...")``, one line, never
another exception. What it guards against (issue 18, a hostile fault campaign):

- :func:`loads_json`: integers of thousands of digits (Python refuses to convert past 4300 digits;
  past 2**63 nothing in a header is meaningful), numbers that overflow to infinity, ``NaN`` and
  ``Infinity`` (not JSON), nesting past the parser's recursion limit, text that is not UTF-8, and
  strings holding a lone surrogate (``"\\ud800"``: legal JSON, but it cannot be printed or encoded).
- :func:`require_int`, :func:`require_float`, :func:`require_str`, :func:`require_list`,
  :func:`require_dict`: a field of the right type, in its bounds, present when required.
- :func:`read_regular_file`: a FIFO, a device or a folder given as a file is refused without
  blocking; a file larger than the format can be is refused before it is read.
- :func:`printable`: a file's string made safe for a terminal (control characters, escapes and
  surrogates shown as ``\\x1b``-style escapes), for everything ``info`` and ``evaluate`` print.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import stat
from collections.abc import Callable
from typing import Any, NoReturn

MAX_JSON_INT = 2**63 - 1
"""The largest magnitude of a JSON integer in any header (an int64); more is a damaged file."""

MAX_STR_LEN = 4096
"""The default longest header string (a class name, a source, a user id)."""

_MAX_INT_DIGITS = len(str(MAX_JSON_INT))


class JSONValueError(ValueError):
    """A JSON value this layer refuses (raised inside the parser's hooks)."""


def _parse_int(s: str) -> int:
    digits = s.lstrip("-")
    if len(digits) > _MAX_INT_DIGITS or abs(int(s)) > MAX_JSON_INT:
        raise JSONValueError(f"integer {s[:20]}... beyond ±2**63" if len(s) > 20 else s)
    return int(s)


def _parse_float(s: str) -> float:
    x = float(s)
    if not math.isfinite(x):
        raise JSONValueError(f"number {s[:20]}{'...' if len(s) > 20 else ''} overflows a float")
    return x


def _parse_constant(s: str) -> NoReturn:
    raise JSONValueError(f"{s} is not a JSON number")


def _is_surrogate_free(s: str) -> bool:
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def parse_json(
    text: str, *, object_pairs_hook: Callable[[list[tuple[str, Any]]], Any] | None = None
) -> Any:
    """``json.loads`` with the bounds of :func:`loads_json`, for a loader that words its own
    messages: raises :class:`JSONValueError` (a huge integer, 1e400, ``NaN``) besides what
    ``json.loads`` raises. Lone surrogates are left to :func:`lone_surrogate`."""
    return json.loads(
        text,
        parse_int=_parse_int,
        parse_float=_parse_float,
        parse_constant=_parse_constant,
        object_pairs_hook=object_pairs_hook,
    )


def lone_surrogate(doc: Any) -> str | None:
    """The first string (key or value) of a parsed document holding a lone surrogate."""
    return _check_strings(doc)


def _check_strings(doc: Any) -> str | None:
    """The first string (key or value) of ``doc`` holding a lone surrogate, else ``None``."""
    stack = [doc]
    while stack:
        v = stack.pop()
        if isinstance(v, str):
            if not _is_surrogate_free(v):
                return v
        elif isinstance(v, dict):
            stack.extend(v.keys())
            stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
    return None


def loads_json(
    text: str | bytes,
    where: str,
    error: type[Exception],
    *,
    refusal: str = "not valid JSON",
    object_pairs_hook: Callable[[list[tuple[str, Any]]], Any] | None = None,
    constants_ok: bool = False,
) -> Any:
    """Parse ``text`` (UTF-8 bytes or str) as strict JSON; every problem is ``error``.

    ``refusal`` is the message's phrase: ``"<where>: <refusal> (<why>)"``. ``constants_ok`` lets
    ``NaN`` and ``Infinity`` through, for a format whose own field checks name the field.
    """

    def fail(why: str) -> NoReturn:
        raise error(f"{where}: {refusal} ({why})")

    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            fail(f"not UTF-8 text: byte {exc.start}: {exc.reason}")
    try:
        doc = json.loads(
            text,
            parse_int=_parse_int,
            parse_float=_parse_float,
            parse_constant=float if constants_ok else _parse_constant,
            object_pairs_hook=object_pairs_hook,
        )
    except RecursionError:
        fail("nested too deeply")
    except JSONValueError as exc:
        fail(str(exc))
    except json.JSONDecodeError as exc:
        fail(str(exc)[:200])
    except ValueError as exc:  # a hook of the caller's (duplicate keys, ...)
        fail(str(exc)[:200])
    bad = _check_strings(doc)
    if bad is not None:
        fail(f"string '{printable(bad, 40)}' holds a lone surrogate, expected Unicode text")
    return doc


_UNSAFE = re.compile(
    "[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e"
    "\u2066-\u2069\ud800-\udfff]"
)
"""Characters a terminal acts on or that reorder text: C0 (but tab and newline), DEL, C1, the
bidirectional marks, overrides and isolates, the line separators, and lone surrogates (which
cannot even be encoded)."""

_ONE_LINE_UNSAFE = re.compile(_UNSAFE.pattern[:-1] + "\t\n]")


def printable(text: object, limit: int | None = None, *, one_line: bool = False) -> str:
    """``text`` safe to print: each character of :data:`_UNSAFE` (and with ``one_line`` also
    tab and newline) as its ``\\xNN`` / ``\\uNNNN`` escape; cut at ``limit`` characters
    (``...`` appended). Strings that come from files (class names, sources, a header's text, an
    error naming them) go through this before they reach the terminal, so a crafted file can
    neither clear the screen nor fake a line of output.
    """
    pattern = _ONE_LINE_UNSAFE if one_line else _UNSAFE

    def escape(m: re.Match[str]) -> str:
        c = ord(m.group())
        return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}"

    s = str(text)
    cut = limit is not None and len(s) > limit
    return pattern.sub(escape, s[:limit] if cut else s) + ("..." if cut else "")


def _kind(v: object) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, str):
        return f"the string '{printable(v, 40)}'"
    if isinstance(v, (int, float)):
        return repr(v)[:40]
    return f"a JSON {type(v).__name__}"


def _get(doc: dict, field: str, where: str, error: type[Exception], required: bool, default: Any):
    if field in doc:
        return doc[field]
    if required:
        raise error(f"{where}: missing field {field!r}")
    return default


def require_int(
    doc: dict,
    field: str,
    where: str,
    error: type[Exception],
    *,
    lo: int,
    hi: int,
    default: int | None = None,
) -> int:
    """``doc[field]`` as an integer in ``[lo, hi]`` (``true`` and ``1.0`` are not integers);
    absent: ``default``, or an error when ``default`` is ``None``."""
    v = _get(doc, field, where, error, default is None, default)
    if type(v) is not int or not lo <= v <= hi:
        raise error(f"{where}: {field} is {_kind(v)}, expected an integer {lo} to {hi}")
    return v


def require_float(
    doc: dict,
    field: str,
    where: str,
    error: type[Exception],
    *,
    lo: float,
    hi: float,
    lo_open: bool = False,
    default: float | None = None,
    unit: str = "",
) -> float:
    """``doc[field]`` as a finite number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``)."""
    v = _get(doc, field, where, error, default is None, default)
    ok = isinstance(v, (int, float)) and not isinstance(v, bool)
    x = float(v) if ok and abs(v) <= 1e308 else math.nan
    if not (math.isfinite(x) and (lo < x if lo_open else lo <= x) and x <= hi):
        span = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}"
        raise error(f"{where}: {field} is {_kind(v)}, expected a finite number in {span}")
    return x


def require_str(
    doc: dict,
    field: str,
    where: str,
    error: type[Exception],
    *,
    default: str | None = None,
    max_len: int = MAX_STR_LEN,
    control_ok: bool = False,
) -> str:
    """``doc[field]`` as a string of at most ``max_len`` characters, with no lone surrogate and
    (unless ``control_ok``) no control character."""
    v = _get(doc, field, where, error, default is None, default)
    if not isinstance(v, str):
        raise error(f"{where}: {field} is {_kind(v)}, expected a string")
    check_text(v, field, where, error, max_len=max_len, control_ok=control_ok)
    return v


def check_text(
    v: str,
    field: str,
    where: str,
    error: type[Exception],
    *,
    max_len: int = MAX_STR_LEN,
    control_ok: bool = False,
) -> None:
    """Refuse a string that is too long, holds a lone surrogate or (unless ``control_ok``) a
    control character."""
    if len(v) > max_len:
        raise error(f"{where}: {field} is {len(v)} characters long, expected at most {max_len}")
    if not _is_surrogate_free(v):
        raise error(f"{where}: {field} '{printable(v, 40)}' holds a lone surrogate")
    if not control_ok and _ONE_LINE_UNSAFE.search(v):
        raise error(
            f"{where}: {field} '{printable(v, 40)}' holds a control character, "
            f"expected printable text"
        )


def require_list(
    doc: dict,
    field: str,
    where: str,
    error: type[Exception],
    *,
    non_empty: bool = False,
    default: list | None = None,
    item: Callable[[Any], bool] | None = None,
    item_kind: str = "",
) -> list:
    """``doc[field]`` as a JSON list (non-empty when ``non_empty``), each element passing
    ``item`` (described as ``item_kind`` in the message)."""
    v = _get(doc, field, where, error, default is None, default)
    if not isinstance(v, list):
        raise error(
            f"{where}: {field} is {_kind(v)}, expected a list{item_kind and ' of ' + item_kind}"
        )
    if non_empty and not v:
        raise error(f"{where}: {field} is empty, expected at least one {item_kind or 'element'}")
    if item is not None:
        for i, x in enumerate(v):
            if not item(x):
                raise error(f"{where}: {field}[{i}] is {_kind(x)}, expected {item_kind}")
    return v


def require_dict(
    doc: dict, field: str, where: str, error: type[Exception], *, default: dict | None = None
) -> dict:
    """``doc[field]`` as a JSON object."""
    v = _get(doc, field, where, error, default is None, default)
    if not isinstance(v, dict):
        raise error(f"{where}: {field} is {_kind(v)}, expected a JSON object")
    return v


DIGEST_FIELD = "sha256"
"""The field of a JSON file (and of an archive's header) holding its SHA-256 content digest."""


def json_digest(doc: dict) -> str:
    """The SHA-256 of ``doc`` but its :data:`DIGEST_FIELD`, as canonical JSON (sorted keys, no
    blanks), in lowercase hex."""
    plain = json.loads(json.dumps({k: v for k, v in doc.items() if k != DIGEST_FIELD}))
    text = json.dumps(plain, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_json_digest(doc: dict, where: str, error: type[Exception], noun: str) -> bool:
    """Check ``doc``'s digest; ``False`` when it has none (a file written before digests)."""
    want = doc.get(DIGEST_FIELD)
    if want is None:
        return False
    if not isinstance(want, str) or not re.fullmatch(r"[0-9a-f]{64}", want):
        raise error(f"{where}: {DIGEST_FIELD} is {_kind(want)}, expected 64 lowercase hex digits")
    got = json_digest(doc)
    if got != want:
        raise error(
            f"{where}: content does not match its SHA-256 digest ({DIGEST_FIELD} {want[:16]}..., "
            f"content {got[:16]}...): the {noun} was changed after it was written"
        )
    return True


def check_regular_file(path: str | os.PathLike, where: str, error: type[Exception]) -> None:
    """Refuse anything but a regular file (a FIFO would block the reader forever)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except OSError as exc:
        raise error(f"{where}: cannot be read ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{where}: is a folder, expected a file")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{where}: is not a regular file (a FIFO, socket or device), expected a file")


def read_regular_file(
    path: str | os.PathLike, where: str, error: type[Exception], *, max_bytes: int
) -> bytes:
    """The bytes of ``path``, a regular file of at most ``max_bytes``; anything else is ``error``.

    The file is opened non-blocking and checked on the open descriptor, so a FIFO swapped in after
    a check never blocks the reader.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except IsADirectoryError:
        raise error(f"{where}: is a folder, expected a file") from None
    except OSError as exc:
        raise error(f"{where}: cannot be read ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise error(f"{where}: is a folder, expected a file")
        if not stat.S_ISREG(st.st_mode):
            raise error(
                f"{where}: is not a regular file (a FIFO, socket or device), expected a file"
            )
        if st.st_size > max_bytes:
            raise error(f"{where}: is {st.st_size} bytes, expected at most {max_bytes}")
        try:
            data = f.read(max_bytes + 1)
        except OSError as exc:
            raise error(f"{where}: cannot be read ({exc.strerror})") from None
    if len(data) > max_bytes:
        raise error(f"{where}: is over {max_bytes} bytes, expected at most {max_bytes}")
    return data
