"""The robot commands of the paper's Table I (Neto et al., II.A), and ``NONE`` (nothing spotted).

Ten gestures map to eighteen distinct commands (:mod:`teleop.commands.command_map` holds the table);
:class:`Command` adds the explicit null command ``NONE``, nineteen members in all. A command's value
is its label (``"X+"``, ``"RZ-"``, ``"VACUUM_ON"``).
"""

from __future__ import annotations

import enum

from teleop.errors import CommandError

__all__ = ["Command"]

_UNICODE_MINUS = "\u2212"  # the paper and issue texts write "X−"; accept it as "-"


class Command(enum.Enum):
    """One robot command of Table I, or ``NONE`` (no gesture spotted). The value is the label."""

    NONE = "NONE"
    STOP = "STOP"
    X_PLUS = "X+"
    X_MINUS = "X-"
    Y_PLUS = "Y+"
    Y_MINUS = "Y-"
    Z_PLUS = "Z+"
    Z_MINUS = "Z-"
    RX_PLUS = "RX+"
    RX_MINUS = "RX-"
    RY_PLUS = "RY+"
    RY_MINUS = "RY-"
    RZ_PLUS = "RZ+"
    RZ_MINUS = "RZ-"
    SAVE_POSE = "SAVE_POSE"
    RETURN_TO_POSE = "RETURN_TO_POSE"
    LOOP = "LOOP"
    VACUUM_ON = "VACUUM_ON"
    VACUUM_OFF = "VACUUM_OFF"

    @property
    def label(self) -> str:
        """Short human label: ``"X+"``, ``"RZ-"``, ``"STOP"``, ``"VACUUM_ON"``."""
        return self.value

    @classmethod
    def parse(cls, text: str) -> Command:
        """The command named by a label (``"X+"``) or an enum name (``"X_PLUS"``), case-insensitive.

        Raises:
            CommandError: ``text`` names no command; the message lists the valid labels.
        """
        if isinstance(text, Command):
            return text
        if not isinstance(text, str):
            raise CommandError(f"expected a command name (str), got {type(text).__name__} {text!r}")
        key = text.strip().replace(_UNICODE_MINUS, "-").upper()
        found = _BY_KEY.get(key)
        if found is None:
            valid = ", ".join(c.label for c in cls)
            raise CommandError(f"unknown command {text!r}; expected one of: {valid}")
        return found

    @property
    def is_translation(self) -> bool:
        """X±, Y±, Z±: the TCP moves along a world axis."""
        return self in _TRANSLATIONS

    @property
    def is_rotation(self) -> bool:
        """RX±, RY±, RZ±: the tool turns about a world axis through the TCP."""
        return self in _ROTATIONS

    @property
    def is_jog(self) -> bool:
        """A translation or a rotation."""
        return self in _TRANSLATIONS or self in _ROTATIONS

    @property
    def is_one_shot(self) -> bool:
        """Fires once and starts no motion: SAVE_POSE, VACUUM_ON, VACUUM_OFF."""
        return self in _ONE_SHOT

    @property
    def axis(self) -> int | None:
        """World axis of a jog (0 = x, 1 = y, 2 = z); ``None`` for a command that is not a jog."""
        found = _AXIS_SIGN.get(self)
        return None if found is None else found[0]

    @property
    def sign(self) -> int | None:
        """Direction of a jog along/about :attr:`axis` (+1 or −1); ``None`` for a non-jog."""
        found = _AXIS_SIGN.get(self)
        return None if found is None else found[1]


_TRANSLATIONS = frozenset(
    {
        Command.X_PLUS,
        Command.X_MINUS,
        Command.Y_PLUS,
        Command.Y_MINUS,
        Command.Z_PLUS,
        Command.Z_MINUS,
    }
)
_ROTATIONS = frozenset(
    {
        Command.RX_PLUS,
        Command.RX_MINUS,
        Command.RY_PLUS,
        Command.RY_MINUS,
        Command.RZ_PLUS,
        Command.RZ_MINUS,
    }
)
_ONE_SHOT = frozenset({Command.SAVE_POSE, Command.VACUUM_ON, Command.VACUUM_OFF})
_AXIS_SIGN: dict[Command, tuple[int, int]] = {}
for _c in _TRANSLATIONS | _ROTATIONS:
    _AXIS_SIGN[_c] = ("XYZ".index(_c.value[-2]), 1 if _c.value[-1] == "+" else -1)
_BY_KEY: dict[str, Command] = {}
for _c in Command:
    _BY_KEY[_c.name] = _c
    _BY_KEY[_c.value.upper()] = _c
del _c
