"""Shared pieces of the subcommands: errors, progress on stderr, JSON output (a file or stdout)."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

from glove.atomic import atomic_write
from glove.errors import GloveError
from glove.validation import printable
from spotting.errors import SpottingError
from teleop.errors import TeleopError

if TYPE_CHECKING:  # pragma: no cover
    from teleop.sim.robot import RobotSpec


class UsageError(Exception):
    """Bad usage or bad input detected by the CLI itself: exit status 2."""


class TaskFailed(Exception):
    """The task ran but failed (e.g. a target not met, a device lost mid-run): exit status 1."""


INPUT_ERRORS: tuple[type[BaseException], ...] = (UsageError, GloveError, SpottingError, TeleopError)
"""Errors reported as one line on stderr with exit status 2."""


STDOUT = "-"
"""``--json -``: the JSON goes to standard output."""


@dataclass(frozen=True)
class JsonTarget:
    """Where ``--json`` writes: a file (atomically: temp file + rename) or standard output.

    Attributes:
        path: the file, or ``None`` for standard output.
        stream: the standard output the JSON goes to (bound by :func:`json_stdout`; ``None``:
            ``sys.stdout`` at the time of writing).
    """

    path: Path | None
    stream: TextIO | None = None

    @classmethod
    def parse(cls, text: str) -> JsonTarget:
        """The argparse type of ``--json``: ``-`` is standard output, anything else a file."""
        return cls(None if text == STDOUT else Path(text))

    @property
    def to_stdout(self) -> bool:
        return self.path is None

    def __str__(self) -> str:
        return STDOUT if self.path is None else str(self.path)

    def check(self) -> None:
        """Fail before any work when the file's folder does not exist.

        Raises:
            UsageError: naming the option and the folder.
        """
        if self.path is not None and not self.path.parent.is_dir():
            raise UsageError(f"--json {self.path}: folder {self.path.parent} does not exist")

    def write(self, data: object) -> None:
        """Write ``data`` as JSON (NaN and infinities as ``null``)."""
        text = dumps_compact(_finite(data)) + "\n"
        if self.path is None:
            out = self.stream if self.stream is not None else sys.stdout
            out.write(text)
            out.flush()
            return
        self.check()
        with atomic_write(self.path, "w", encoding="utf-8") as f:
            f.write(text)


def _row(obj: object) -> bool:
    """Scalars only, or a list of scalars: what a list or a row prints on one line."""
    if isinstance(obj, list):
        return all(not isinstance(v, (list, dict)) for v in obj)
    return not isinstance(obj, dict)


def dumps_compact(data: object, indent: int = 2) -> str:
    """JSON indented like ``json.dumps(indent=2)``, but with each list of scalars, and each element
    of a list that is a dict of such values (one tick of a per-tick trace), on one line: a long
    trace is a line a tick instead of some twenty, and a summary still reads a key a line.
    ``json.loads`` gives back exactly what it gives for ``json.dumps``."""
    plain = json.loads(json.dumps(data, default=_default))

    def fmt(obj: object, depth: int, element: bool) -> str:
        if _row(obj) or (element and isinstance(obj, dict) and all(_row(v) for v in obj.values())):
            return json.dumps(obj, separators=(", ", ": "))
        pad, inner = " " * (indent * depth), " " * (indent * (depth + 1))
        if isinstance(obj, dict):
            if not obj:
                return "{}"
            items = [f"{inner}{json.dumps(k)}: {fmt(v, depth + 1, False)}" for k, v in obj.items()]
            return "{\n" + ",\n".join(items) + "\n" + pad + "}"
        assert isinstance(obj, list)
        rows = [inner + fmt(v, depth + 1, True) for v in obj]
        return "[\n" + ",\n".join(rows) + "\n" + pad + "]"

    return fmt(plain, 0, False)


def add_common(
    parser: argparse.ArgumentParser, *, json_out: bool = False, quiet: bool = True
) -> None:
    """Add the options every writing/long subcommand shares."""
    if json_out:
        parser.add_argument(
            "--json",
            metavar="PATH",
            type=JsonTarget.parse,
            help=f"write a machine-readable summary to PATH ('{STDOUT}': standard output, "
            "and the report to standard error)",
        )
    if quiet:
        parser.add_argument(
            "--quiet",
            action="store_true",
            help="no progress on stderr (else: a bar on a terminal; piped, a line with the "
            f"elapsed time and ETA at most every {PROGRESS_EVERY_S:g} s)",
        )


DEFAULT_JOBS = 2
"""``--jobs`` when not given: the cores of the machine the project is measured on."""


class _StoreGiven(argparse.Action):
    """Store the value as ``store`` does and note the option as given (see
    :func:`job_options_given`)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, values)
        given = getattr(namespace, "_job_options_given", ())
        namespace._job_options_given = (*given, option_string)


def add_seed(parser: argparse.ArgumentParser, default: int | None, help: str) -> None:
    """``--seed N``: one definition for every command (an integer >= 0)."""
    parser.add_argument("--seed", type=non_negative_int, default=default, metavar="N", help=help)


def add_mode(parser: argparse.ArgumentParser, default: str | None, help: str) -> None:
    """``--mode hold|latched``: one definition for every command (the value's name, any case)."""
    parser.add_argument("--mode", type=jog_mode_name, default=default, metavar="MODE", help=help)


def jog_mode_name(text: str) -> str:
    """``hold`` or ``latched`` (any case), as its lower-case name."""
    name = text.lower()
    if name not in ("hold", "latched"):
        raise argparse.ArgumentTypeError(f"expected one of hold, latched, got {text!r}")
    return name


def add_robot(parser: argparse.ArgumentParser) -> None:
    """``--robot NAME|SPEC.json``: the arm of the cell (:mod:`teleop.sim.robot`)."""
    from teleop.sim.robot import DEFAULT_ROBOT, robot_names

    parser.add_argument(
        "--robot",
        type=robot_arg,
        metavar="NAME|SPEC.json",
        help=f"the arm: a built-in robot ({', '.join(robot_names())}) or a robot spec file "
        f"(docs/robot-cell.md; default {DEFAULT_ROBOT})",
    )


def robot_arg(text: str) -> RobotSpec:
    """A robot by built-in name or spec path; argparse's error (exit 2) names what is wrong."""
    from teleop.sim.robot import RobotSpecError, load_robot

    try:
        return load_robot(text)
    except RobotSpecError as exc:
        raise argparse.ArgumentTypeError(printable(exc, one_line=True)) from None


def add_job_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--jobs N``, ``--backend process|ray`` and ``--ray-address ADDR``: where independent
    jobs run (:func:`spotting.experiments.jobs.run_jobs`)."""
    from spotting.experiment_settings import BACKENDS

    parser.add_argument(
        "--jobs",
        type=positive_int,
        default=DEFAULT_JOBS,
        action=_StoreGiven,
        metavar="N",
        help="worker processes (default: %(default)s, the machine's cores; 1 = in this process); "
        "with --backend ray and no --ray-address, the CPUs of the local Ray instance",
    )
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default=BACKENDS[0],
        action=_StoreGiven,
        help="where the jobs run: this machine's process pool (default) or Ray tasks "
        "(needs the [cluster] extra)",
    )
    parser.add_argument(
        "--ray-address",
        default=None,
        action=_StoreGiven,
        metavar="ADDR",
        help="with --backend ray: a running Ray cluster (ray://HEAD:10001, HEAD:6379 or auto); "
        "default: start a local Ray instance",
    )


def job_options_given(args: argparse.Namespace) -> tuple[str, ...]:
    """The options of :func:`add_job_options` given on the command line, in their order."""
    return tuple(getattr(args, "_job_options_given", ()))


@contextlib.contextmanager
def json_stdout(args: argparse.Namespace) -> Iterator[None]:
    """Run a subcommand with its ``--json`` target checked and, for ``-``, stdout kept for JSON.

    With ``--json -`` the JSON alone goes to standard output: everything else the subcommand
    prints goes to standard error while it runs, so standard output stays valid JSON.

    Raises:
        UsageError: the ``--json`` file's folder does not exist (before the subcommand runs).
    """
    target = getattr(args, "json", None)
    if not isinstance(target, JsonTarget):
        yield
        return
    target.check()
    if not target.to_stdout:
        yield
        return
    args.json = replace(target, stream=sys.stdout)
    with contextlib.redirect_stdout(sys.stderr):
        yield


@contextlib.contextmanager
def sigterm_as_interrupt(into: list[str] | None = None) -> Iterator[list[str]]:
    """While the block runs, SIGTERM and SIGHUP (a closed terminal or SSH session) end it as
    Ctrl-C does (a KeyboardInterrupt), so every output is written as on Ctrl-C; and the first of
    these signals (Ctrl-C included) begins the ending: any further SIGINT, SIGTERM or SIGHUP is
    held until the block ends (:func:`glove.atomic.signals_held`), then raises KeyboardInterrupt
    there. So a second Ctrl-C a moment after the first cannot cut the writing of the outputs short:
    a command writes them inside the block. SIGKILL still ends the process at once.

    Yields a list that holds the name of the signal that began the ending (``"SIGTERM"``,
    ``"SIGHUP"``; empty for Ctrl-C), so a summary can say which signal ended the work (``into``,
    when given, is that list: a caller outside the block sees it too). A signal that is ignored
    (``nohup`` ignores SIGHUP; a background job, SIGINT) stays ignored. Outside the main thread (no
    signal handlers there) it changes nothing.
    """
    from glove.atomic import hold_signals, release_signals

    got: list[str] = [] if into is None else into
    begun = held = False

    def handler(signum: int, frame: object) -> None:
        nonlocal begun, held
        if not begun:  # the first: the ending begins; what comes later waits for its end
            begun = True
            held = hold_signals()
            if signum != signal.SIGINT:
                got.append(signal.Signals(signum).name)
        raise KeyboardInterrupt

    wanted = [signal.SIGINT, signal.SIGTERM] + (
        [signal.SIGHUP] if hasattr(signal, "SIGHUP") else []
    )
    if threading.current_thread() is not threading.main_thread():
        yield got
        return
    old = {}
    for s in wanted:
        current = signal.getsignal(s)
        if current == signal.SIG_IGN or current is None:
            continue  # ignored (nohup, a background job), or not Python's to restore
        if s == signal.SIGINT and current is not signal.default_int_handler:
            continue  # someone else's Ctrl-C handler
        old[s] = signal.signal(s, handler)
    try:
        yield got
    finally:
        try:
            if held:
                held = False
                release_signals()  # a signal held through the ending raises KeyboardInterrupt
        finally:
            for s, h in old.items():
                signal.signal(s, h)


LOCK_FILE = ".lock"
"""The file in an output folder that a command holds locked while it writes there."""


@contextlib.contextmanager
def folder_lock(folder: Path, command: str) -> Iterator[None]:
    """Hold ``folder/.lock`` (``flock``, exclusive) while the block runs, so two runs of
    ``command`` never write the same files at once; the lock file holds the holder's pid. The
    lock goes with the process however it ends (the kernel drops it, SIGKILL included); the
    empty file stays.

    Raises:
        UsageError: another process holds it: ``DIR is in use by another demo (pid N)``, at once.
    """
    import fcntl

    path = folder / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise UsageError(f"{folder}: cannot create {path} ({exc.strerror or exc})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise UsageError(f"{folder} is in use by another {command} (pid {holder})") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            os.ftruncate(fd, 0)
    finally:
        os.close(fd)  # releases the lock


def _finite(obj):
    """JSON has no NaN/inf: replace them with None so other tools can parse the file."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def npz_out(
    path: Path,
    force: bool | None = None,
    option: str = "--out",
    *,
    what: str = "file",
    csv: bool = False,
) -> Path:
    """The file an ``--out`` option names, checked before any work: ``.npz``, appended when the
    name has no suffix (as the savers do, and the report's ``wrote`` path says), or with ``csv``
    a ``.csv`` export (any case); any other suffix is refused rather than silently written as
    ``FILE.SUFFIX.npz``. Its folder exists, and (unless ``force`` is None) it does not exist yet
    unless ``force``.

    Raises:
        UsageError: naming the option and the path (``what``: ``"recording"``, ``"model"``).
    """
    if path.suffix == ".npz" or (csv and path.suffix.lower() == ".csv"):
        out = path
    elif path.suffix == "":
        out = path.with_name(path.name + ".npz")
    else:
        export = " or a .csv export" if csv else ""
        raise UsageError(
            f"{option} {path}: expected a .npz {what}{export}, not {path.suffix!r} "
            "(without a suffix .npz is appended)"
        )
    if not out.parent.is_dir():
        raise UsageError(f"{option} {out}: folder {out.parent} does not exist")
    if force is not None and out.exists() and not force:
        raise UsageError(f"{option} {out}: file exists; choose another name or pass --force")
    return out


def write_json(target: JsonTarget | str | os.PathLike[str], data: object) -> None:
    """Write ``data`` as JSON to a ``--json`` target, or to a file path (atomically)."""
    if not isinstance(target, JsonTarget):
        target = JsonTarget(Path(target))
    target.write(data)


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


PROGRESS_EVERY_S = 10.0
"""Off a terminal, the least time [s] between two progress lines (the first and the last step are
always written): a log gets a line every 10 s of long work, not one per step."""


def clock_text(seconds: float) -> str:
    """A duration as ``M:SS`` or ``H:MM:SS`` (whole seconds, rounded down)."""
    s = max(0, int(seconds))
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def _is_tty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # no isatty, or closed
        return False


class Progress:
    """Progress of long work on stderr, the one used by every subcommand (``--quiet``: none).

    On a terminal, a tqdm bar with its rate and ETA. Otherwise (piped, a log file, CI) one plain
    line per step, flushed, at most one every ``every_s`` seconds besides the first and the last
    step, e.g. ``evaluate: 3/12 folds, 1:02 elapsed, ETA 2:15; ours user 3: 24-way 81.2 %``.
    ``update(0, note)`` changes the note only (a line if one is due); :meth:`start` writes the
    ``0/N`` line; :meth:`done` writes the last line unless the last one written was the final
    state. tqdm is imported only for a terminal,
    so that building the parser stays light (``tests/cli/test_light_import.py``).

    Args:
        label: the line's first word(s), e.g. the subcommand.
        total: the number of steps (``None``: unknown, no ETA; settable later).
        unit: what a step is (``"folds"``, ``"epochs"``), after the count.
        quiet: write nothing.
        stream: where to write (default: ``sys.stderr`` when made).
        clock: seconds, monotonic (injected by tests: the 10 s rule is tested on a fake clock).
        every_s: the least time between two plain lines.
    """

    def __init__(
        self,
        label: str,
        total: int | None = None,
        *,
        unit: str = "",
        quiet: bool = False,
        stream: TextIO | None = None,
        clock: Callable[[], float] = time.monotonic,
        every_s: float = PROGRESS_EVERY_S,
    ):
        self.label = label
        self.unit = unit
        self.n = 0
        self.note = ""
        self.enabled = not quiet
        self.every_s = every_s
        self._total = total
        self._stream = sys.stderr if stream is None else stream
        self._clock = clock
        self._start = clock()
        self._last_t = self._start  # when the last plain line was written (or the start)
        self._shown: tuple[int, str] | None = None  # (n, note) of the last plain line
        self._closed = False
        self._bar = None
        if self.enabled and _is_tty(self._stream):
            from tqdm import tqdm  # here, not at import: --help stays light

            self._bar = tqdm(
                total=total, desc=label, unit=unit or "it", file=self._stream, dynamic_ncols=True
            )

    @property
    def total(self) -> int | None:
        return self._total

    @total.setter
    def total(self, value: int | None) -> None:
        self._total = value
        if self._bar is not None and self._bar.total != value:
            self._bar.total = value

    def start(self, note: str = "") -> None:
        """Off a terminal, write the ``0/N`` line now: long work whose first step takes minutes
        says at once that it runs and how many steps it has (a terminal shows its bar already)."""
        if note:
            self.note = printable(note, one_line=True)
        if self.enabled and self._bar is None and not self._closed:
            self._write(self._clock())

    def update(self, n: int = 1, note: str = "") -> None:
        """``n`` more steps done (0: the note only); ``note`` says what was just done."""
        self.n += n
        if note:
            self.note = printable(note, one_line=True)
        if not self.enabled or self._closed:
            return
        if self._bar is not None:
            if note:
                self._bar.set_postfix_str(self.note, refresh=False)
            self._bar.update(n)
            return
        now = self._clock()
        shown = -1 if self._shown is None else self._shown[0]  # the count of the last line
        first = self.n > 0 and shown <= 0
        last = self._total is not None and self.n >= self._total and shown != self.n
        if first or last or now - self._last_t >= self.every_s:
            self._write(now)

    def update_to(self, n: int, note: str = "") -> None:
        """As :meth:`update`, to ``n`` steps done in all."""
        self.update(n - self.n, note)

    def done(self, note: str = "") -> None:
        """The work is over: close the bar, or write the final line unless it was the last one."""
        if note:
            self.note = printable(note, one_line=True)
        if not self.enabled or self._closed:
            return
        self._closed = True
        if self._bar is not None:
            if note:
                self._bar.set_postfix_str(self.note, refresh=False)
            self._bar.close()
            return
        if self._shown is None and self.n == 0:
            return  # no step and no line: nothing to close (e.g. stopped before it began)
        if self._shown != (self.n, self.note) or self._total is None:
            self._write(self._clock(), final=True)

    def line(self, now: float, *, final: bool = False) -> str:
        """The plain line at time ``now`` (of ``clock``)."""
        elapsed = now - self._start
        count = (
            f"{self.n}/{self._total}"
            if self._total is not None
            else (str(self.n) if self.n else "")
        )
        parts = [f"{count} {self.unit}".strip()] if count else []
        parts.append(f"{clock_text(elapsed)} elapsed")
        if self._total is not None and 0 < self.n < self._total and not final:
            parts.append(f"ETA {clock_text(elapsed / self.n * (self._total - self.n))}")
        if final:
            parts.append("done")
        return f"{self.label}: {', '.join(parts)}" + (f"; {self.note}" if self.note else "")

    def _write(self, now: float, *, final: bool = False) -> None:
        self._stream.write(self.line(now, final=final) + "\n")
        self._stream.flush()
        self._last_t = now
        self._shown = (self.n, self.note)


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
