"""Shared pieces of the subcommands: errors, progress on stderr, atomic JSON output."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

from glove.atomic import atomic_write
from glove.errors import GloveError
from spotting.errors import SpottingError
from teleop.errors import TeleopError


class UsageError(Exception):
    """Bad usage or bad input detected by the CLI itself: exit status 2."""


class TaskFailed(Exception):
    """The task ran but failed (e.g. a target not met, a device lost mid-run): exit status 1."""


INPUT_ERRORS: tuple[type[BaseException], ...] = (UsageError, GloveError, SpottingError, TeleopError)
"""Errors reported as one line on stderr with exit status 2."""


def add_common(parser, *, json_out: bool = False, quiet: bool = True) -> None:
    """Add the options every writing/long subcommand shares."""
    if json_out:
        parser.add_argument(
            "--json", metavar="PATH", type=Path, help="write a machine-readable summary here"
        )
    if quiet:
        parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _finite(obj):
    """JSON has no NaN/inf: replace them with None so other tools can parse the file."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def write_json(path: str | os.PathLike, data: object) -> None:
    """Write ``data`` as JSON to ``path`` atomically (temp file + rename)."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        raise UsageError(f"--json {path}: folder {path.parent} does not exist")
    with atomic_write(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(_finite(data), indent=2, default=_default) + "\n")


def _default(obj):
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    if hasattr(obj, "name") and hasattr(obj, "value"):  # Enum
        return obj.name
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


class Progress:
    """A one-line progress counter on stderr; silent when ``quiet`` or when stderr is not a terminal."""

    def __init__(
        self, label: str, total: int | None = None, *, quiet: bool = False, every_s: float = 0.2
    ):
        self.label = label
        self.total = total
        self.enabled = not quiet and sys.stderr.isatty()
        self.every_s = every_s
        self._last = 0.0
        self.n = 0

    def update(self, n: int = 1, note: str = "") -> None:
        self.n += n
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.every_s and (self.total is None or self.n < self.total):
            return
        self._last = now
        of = f"/{self.total}" if self.total else ""
        sys.stderr.write(f"\r{self.label}: {self.n}{of} {note}".ljust(60)[:120])
        sys.stderr.flush()

    def done(self, note: str = "") -> None:
        if self.enabled:
            sys.stderr.write(f"\r{self.label}: done {note}".ljust(60) + "\n")
            sys.stderr.flush()


# argparse types: the parser turns a bad value into "argument --x: expected ..." and exit status 2.
def positive_int(text: str) -> int:
    """An integer >= 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def non_negative_int(text: str) -> int:
    """An integer >= 0 (seeds, ids)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return v


def positive_seconds(text: str) -> float:
    """A finite number of seconds > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a positive number of seconds, got {text!r}"
        ) from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return v
