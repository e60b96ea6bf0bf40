"""The table that turns a spotted gesture plus the glove button into a robot :class:`Command`.

The paper's Table I (Neto et al., II.A) maps ten gestures to the robot's commands; the glove button
selects between two meanings of the same gesture:

=========  ===================  =================
gesture    button on            button off
=========  ===================  =================
G1         STOP                 STOP
G2 … G7    X+ X− Y+ Y− Z+ Z−    RX+ RX− RY+ RY− RZ+ RZ−
G8         SAVE_POSE            SAVE_POSE
G9         RETURN_TO_POSE       LOOP
G10        VACUUM_ON            VACUUM_OFF
=========  ===================  =================

That is twenty (gesture, button) cells and eighteen distinct commands;
:class:`~teleop.commands.command.Command` adds the explicit null command ``NONE`` (nothing spotted),
nineteen members in all.

A :class:`CommandMap` is that table as data, replaceable by a JSON file for other gesture libraries
(e.g. a 30-gesture one). File format (``format`` and ``version`` are checked)::

    {
      "format": "glove-teleop-command-map",
      "version": 1,
      "name": "paper-table-1",
      "gestures": {
        "G1": "STOP",                        # same command for both button states
        "G2": {"on": "X+", "off": "RX+"},    # button on / button off
        ...
      }
    }

Command names in the file are labels (``"X+"``, ``"RZ-"``) or enum names (``"X_PLUS"``), any case. A
gesture that should do nothing is mapped to ``"NONE"`` explicitly: :meth:`CommandMap.lookup` raises
for a gesture the table does not know, so a spotter/table mismatch is found, not silently ignored.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType

from glove.atomic import atomic_write
from glove.validation import (
    JSONValueError,
    lone_surrogate,
    parse_json,
    printable,
    read_regular_file,
)
from teleop.commands.command import Command
from teleop.errors import CommandError

__all__ = ["COMMAND_MAP_FORMAT", "COMMAND_MAP_VERSION", "CommandMap"]

COMMAND_MAP_FORMAT = "glove-teleop-command-map"
COMMAND_MAP_VERSION = 1

_BUTTON_KEYS = {"on": True, "off": False}


class CommandMap:
    """(gesture, button) → :class:`Command`. Immutable; compare with ``==``.

    Args:
        table: every (gesture name, button state) cell of the table.
        name: a short name for logs and files.

    Raises:
        CommandError: an empty gesture name, a non-bool button, a value that is not a ``Command``,
            or a gesture mapped for only one of the two button states.
    """

    def __init__(self, table: Mapping[tuple[str, bool], Command], *, name: str = "custom") -> None:
        cells: dict[tuple[str, bool], Command] = {}
        for key, command in table.items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise CommandError(f"command map key {key!r}: expected a (gesture, button) pair")
            gesture, button = key
            if not isinstance(gesture, str) or not gesture.strip():
                raise CommandError(f"command map key {key!r}: gesture must be a non-empty name")
            if not isinstance(button, bool):
                raise CommandError(f"command map key {key!r}: button must be True or False")
            if not isinstance(command, Command):
                raise CommandError(
                    f"command map entry {key!r}: expected a Command, got {command!r}"
                )
            cells[(gesture, button)] = command
        for gesture, button in cells:
            if (gesture, not button) not in cells:
                state = "off" if button else "on"
                raise CommandError(
                    f"command map: gesture {gesture!r} has no command for button {state}; "
                    "map both button states (use NONE for 'do nothing')"
                )
        if not cells:
            raise CommandError("command map is empty: expected at least one gesture")
        self._table = MappingProxyType(cells)
        self._name = str(name)

    @property
    def name(self) -> str:
        """The table's short name (``"paper-table-1"`` for :meth:`paper`)."""
        return self._name

    @classmethod
    def paper(cls) -> CommandMap:
        """Table I of the paper: ten gestures G1…G10."""
        table: dict[tuple[str, bool], Command] = {}
        for button in (True, False):
            table[("G1", button)] = Command.STOP
            table[("G8", button)] = Command.SAVE_POSE
        on = ("X_PLUS", "X_MINUS", "Y_PLUS", "Y_MINUS", "Z_PLUS", "Z_MINUS")
        for k, name in enumerate(on):
            table[(f"G{k + 2}", True)] = Command[name]
            table[(f"G{k + 2}", False)] = Command["R" + name]
        table[("G9", True)] = Command.RETURN_TO_POSE
        table[("G9", False)] = Command.LOOP
        table[("G10", True)] = Command.VACUUM_ON
        table[("G10", False)] = Command.VACUUM_OFF
        return cls(table, name="paper-table-1")

    def lookup(self, gesture: str | None, button: bool) -> Command:
        """The command for a spotted gesture (``None`` = nothing spotted → ``Command.NONE``).

        Raises:
            CommandError: the gesture is not in the table (the message lists the known gestures).
        """
        if gesture is None:
            return Command.NONE
        try:
            return self._table[(gesture, bool(button))]
        except KeyError:
            raise CommandError(
                f"gesture {gesture!r} is not in command map {self.name!r}; "
                f"known gestures: {', '.join(self.gestures)}"
            ) from None
        except TypeError:  # unhashable gesture
            raise CommandError(f"expected a gesture name or None, got {gesture!r}") from None

    @property
    def gestures(self) -> tuple[str, ...]:
        """The gesture names of the table, in natural order (G2 before G10)."""
        return tuple(sorted({g for g, _ in self._table}, key=_natural_key))

    def check_gestures(self, names: Iterable[str | None]) -> None:
        """Fail fast when a spotter's class names are not all in the table.

        Raises:
            CommandError: naming the missing gestures.
        """
        missing = [n for n in names if n is not None and (n, True) not in self._table]
        if missing:
            raise CommandError(
                f"command map {self.name!r} has no entry for gesture(s) "
                f"{', '.join(map(repr, missing))}; "
                f"known gestures: {', '.join(self.gestures)}"
            )

    def items(self) -> Iterator[tuple[tuple[str, bool], Command]]:
        """Every ((gesture, button), command) cell, gestures in natural order, button on first."""
        for g in self.gestures:
            yield (g, True), self._table[(g, True)]
            yield (g, False), self._table[(g, False)]

    def commands(self) -> frozenset[Command]:
        """The distinct commands the table can produce."""
        return frozenset(self._table.values())

    def __len__(self) -> int:
        return len(self._table)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CommandMap):
            return NotImplemented
        return dict(self._table) == dict(other._table)

    def __hash__(self) -> int:
        return hash(frozenset(self._table.items()))

    def __repr__(self) -> str:
        return f"CommandMap(name={self.name!r}, gestures={len(self.gestures)})"

    # -- JSON -------------------------------------------------------------------------------------

    def to_dict(self) -> dict:
        """The JSON-ready form (see the module docstring)."""
        gestures: dict[str, object] = {}
        for g in self.gestures:
            on, off = self._table[(g, True)], self._table[(g, False)]
            gestures[g] = on.label if on is off else {"on": on.label, "off": off.label}
        return {
            "format": COMMAND_MAP_FORMAT,
            "version": COMMAND_MAP_VERSION,
            "name": self.name,
            "gestures": gestures,
        }

    @classmethod
    def from_dict(cls, data: object, *, source: str = "command map") -> CommandMap:
        """Build from the JSON-ready form; ``source`` names the file in error messages.

        Raises:
            CommandError: a wrong format/version, a missing field, a bad button key or command name.
        """
        if not isinstance(data, dict):
            raise CommandError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != COMMAND_MAP_FORMAT:
            raise CommandError(
                f"{source}: field 'format' is {data.get('format')!r}, "
                f"expected {COMMAND_MAP_FORMAT!r}"
            )
        version = data.get("version")
        if type(version) is not int or version != COMMAND_MAP_VERSION:  # true and 1.0 equal 1
            raise CommandError(
                f"{source}: field 'version' is {version!r:.40}, expected {COMMAND_MAP_VERSION}"
            )
        unknown = set(data) - {"format", "version", "name", "gestures"}
        if unknown:
            raise CommandError(f"{source}: unknown field(s) {', '.join(sorted(unknown))}")
        name = data.get("name", "custom")
        if not isinstance(name, str):
            raise CommandError(f"{source}: field 'name' must be a string, got {name!r}")
        gestures = data.get("gestures")
        if not isinstance(gestures, dict) or not gestures:
            raise CommandError(
                f"{source}: field 'gestures' must be a non-empty object of gesture → command"
            )
        table: dict[tuple[str, bool], Command] = {}
        for gesture, entry in gestures.items():
            where = f"{source}: gesture {gesture!r}"
            try:
                if isinstance(entry, str):
                    table[(gesture, True)] = table[(gesture, False)] = Command.parse(entry)
                elif isinstance(entry, dict):
                    if set(entry) != set(_BUTTON_KEYS):
                        raise CommandError(
                            "expected keys 'on' and 'off', got "
                            f"{', '.join(map(repr, entry)) or 'none'}"
                        )
                    for key, button in _BUTTON_KEYS.items():
                        table[(gesture, button)] = Command.parse(entry[key])
                else:
                    raise CommandError(
                        f"expected a command name or {{'on': ..., 'off': ...}}, got {entry!r}"
                    )
            except CommandError as exc:
                raise CommandError(f"{where}: {exc}") from None
        try:
            return cls(table, name=name)
        except CommandError as exc:
            raise CommandError(f"{source}: {exc}") from None

    @classmethod
    def from_json(cls, path: str | os.PathLike) -> CommandMap:
        """Load a table from a JSON file.

        Raises:
            CommandError: the file is missing, not JSON, has a duplicated gesture, or is malformed.
        """
        path = Path(path)
        where = f"command map {path}"
        if not path.exists():
            raise CommandError(f"{where}: cannot read (No such file or directory)")
        raw = read_regular_file(path, where, CommandError, max_bytes=MAX_MAP_BYTES)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise CommandError(
                f"{where}: not UTF-8 text (byte {exc.start}: {exc.reason})"
            ) from None
        try:
            data = parse_json(text, object_pairs_hook=_no_duplicates)
        except RecursionError:
            raise CommandError(f"{where}: JSON nested too deeply") from None
        except json.JSONDecodeError as exc:
            raise CommandError(
                f"{where}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
            ) from None
        except JSONValueError as exc:  # a huge integer, 1e400, NaN, Infinity
            raise CommandError(f"{where}: not valid JSON ({exc})") from None
        except CommandError as exc:
            raise CommandError(f"{where}: {exc}") from None
        bad = lone_surrogate(data)
        if bad is not None:
            raise CommandError(f"{where}: the string '{printable(bad, 40)}' holds a lone surrogate")
        return cls.from_dict(data, source=f"command map {path}")

    def to_json(self, path: str | os.PathLike) -> None:
        """Write the table as JSON, atomically (temporary file, then rename)."""
        path = Path(path)
        with atomic_write(path, "w", encoding="utf-8") as f:
            f.write(json.dumps(self.to_dict(), indent=2, ensure_ascii=False) + "\n")


MAX_MAP_BYTES = 2**20
"""The largest command map read (1 MiB: thousands of gestures)."""


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise CommandError(f"key {key!r} appears twice")
        out[key] = value
    return out


def _natural_key(name: str) -> tuple:
    """Sort "G2" before "G10": split digits from the rest."""
    parts = re.split(r"([0-9]+)", name)  # ASCII digits only: "²".isdigit() is True but int() fails
    return tuple((0, "", int(p)) if i % 2 else (1, p, 0) for i, p in enumerate(parts))
