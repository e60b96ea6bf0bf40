"""``ButtonLatch``: the glove button selects a gesture's meaning when the gesture is spotted.

Table I gives most gestures two meanings, chosen by the button (G2: X+ with it pressed, RX+
without; G10: VACUUM_ON / VACUUM_OFF). Read on every sample, a button change while a gesture is
still reported changes the command with no new gesture: a hand leaving G10 (VACUUM_OFF) for a
translation, with the button pressed on the way, made the spotter's last samples of G10 a
VACUUM_ON that re-gripped the released box (docs/demo.md). The latch reads the button once, on
the sample where a gesture starts to be reported, and keeps that meaning until the report ends
or changes; to change a gesture's meaning the operator shows it again.
"""

from __future__ import annotations

from teleop.commands.command import Command
from teleop.commands.command_map import CommandMap

__all__ = ["ButtonLatch"]


class ButtonLatch:
    """(reported gesture, button) → :class:`Command`, the button latched at each new report.

    Args:
        command_map: the table.
    """

    def __init__(self, command_map: CommandMap) -> None:
        self.command_map = command_map
        self.reset()

    def reset(self) -> None:
        """Forget the current report (a new stream starts)."""
        self._gesture: str | None = None
        self._button = False

    def command(self, gesture: str | None, button: bool) -> Command:
        """The command for this sample's reported ``gesture`` and glove ``button``."""
        if gesture != self._gesture:
            self._gesture, self._button = gesture, bool(button)
        return self.command_map.lookup(gesture, self._button)
