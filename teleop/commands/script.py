"""Command scripts: commands, each held for a duration, to drive the cell without a glove.

Syntax (``glove-teleop jog --commands``)::

    X+ 1.0; STOP 0.5; VACUUM_ON 0.2; Z- 0.8s

Entries are separated by ``;`` or newlines; blank entries are skipped. An entry is a command label
or name (any case, see :meth:`teleop.commands.command.Command.parse`), whitespace, and a duration in
seconds — a plain decimal number, optionally followed by ``s``. A one-shot command (SAVE_POSE,
VACUUM_ON, VACUUM_OFF) fires once and its duration is the time that then passes, so it may be 0;
every other command needs a duration above 0. :func:`format_command_script` writes the text back,
exactly (``parse(format(x)) == x``).
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from teleop.commands.command import Command
from teleop.errors import CommandError

__all__ = ["ScriptEntry", "format_command_script", "parse_command_script", "script_duration_s"]

_SEPARATORS = re.compile(r"[;\n]")
_DURATION = re.compile(r"\+?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


@dataclass(frozen=True)
class ScriptEntry:
    """One step of a command script: ``command`` held for ``duration_s`` seconds.

    Raises:
        CommandError: ``command`` is not a :class:`Command`, or the duration is not finite,
            negative, or zero for a command that is not one-shot.
    """

    command: Command
    duration_s: float

    def __post_init__(self) -> None:
        if not isinstance(self.command, Command):
            raise CommandError(f"script entry: expected a Command, got {self.command!r}")
        problem = _duration_problem(self.command, self.duration_s)
        if problem:
            raise CommandError(f"script entry {self.command.label}: {problem}")
        object.__setattr__(self, "duration_s", float(self.duration_s))


def _duration_problem(command: Command, d: object) -> str | None:
    """What is wrong with duration ``d`` for ``command``, or None."""
    if isinstance(d, bool) or not isinstance(d, numbers.Real) or not math.isfinite(d):
        return f"duration must be a finite number of seconds, got {d!r}"
    if d < 0 or (d == 0 and not command.is_one_shot):
        need = "≥ 0" if command.is_one_shot else "> 0 (only one-shot commands may take 0)"
        return f"duration must be {need} s, got {d!r}"
    return None


def parse_command_script(text: str) -> list[ScriptEntry]:
    """Parse ``"X+ 1.0; STOP 0.5"`` into entries.

    Raises:
        CommandError: naming the entry (1-based, counting non-blank entries) and its text, and what
            was expected; or an empty script.
    """
    if not isinstance(text, str):
        raise CommandError(f"command script: expected text, got {type(text).__name__}")
    entries: list[ScriptEntry] = []
    for raw in _SEPARATORS.split(text):
        item = raw.strip()
        if not item:
            continue
        where = f"command script entry {len(entries) + 1} ({item!r})"
        parts = item.split()
        if len(parts) != 2:
            raise CommandError(
                f"{where}: expected 'COMMAND SECONDS', e.g. 'X+ 1.0', got {len(parts)} word(s)"
            )
        name, dur = parts
        try:
            command = Command.parse(name)
        except CommandError as exc:
            raise CommandError(f"{where}: {exc}") from None
        number = dur[:-1] if dur[-1:] in ("s", "S") else dur
        if not _DURATION.fullmatch(number):
            raise CommandError(
                f"{where}: duration {dur!r} is not a number of seconds (e.g. 1.0 or 0.5s)"
            )
        problem = _duration_problem(command, float(number))
        if problem:
            raise CommandError(f"{where}: {problem}")
        entries.append(ScriptEntry(command, float(number)))
    if not entries:
        raise CommandError("command script is empty: expected entries like 'X+ 1.0; STOP 0.5'")
    return entries


def format_command_script(entries: Iterable[ScriptEntry]) -> str:
    """The script text of ``entries``; durations are written exactly (``repr`` of the float)."""
    out = []
    for e in entries:
        if not isinstance(e, ScriptEntry):
            raise CommandError(f"format_command_script: expected ScriptEntry items, got {e!r}")
        out.append(f"{e.command.label} {e.duration_s!r}")
    return "; ".join(out)


def script_duration_s(entries: Sequence[ScriptEntry]) -> float:
    """Total duration of a script [s]."""
    return math.fsum(e.duration_s for e in entries)
