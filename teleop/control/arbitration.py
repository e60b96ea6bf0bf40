"""Command arbitration: motion commands that alternate faster than the arm can follow stop it.

The spotter sends a command per glove sample (15 ms) and the controller ticks every 10 ms, so a
stream that alternates every sample (X-, X+, X-, ...) gives the first command of each pair two
ticks out of three: taken at face value it would drive the arm at full speed one way.
:class:`CommandArbiter` sits in the controller's command intake and applies one rule to the
*motion-class* commands (the jogs, STOP, RETURN_TO_POSE and LOOP; NONE and the one-shots are not
motion and are never held back):

- a **switch** is a motion-class command different from the previous one;
- a switch is passed on at once, unless the previous switch came within ``window_s`` (0.1 s, the
  hold-to-jog timeout): then the arbiter is in **conflict** and the controller stops the motion
  (ramped like STOP, status CONFLICT on every tick of the conflict);
- the conflict ends when no switch has come for longer than ``window_s`` (one command alone for
  the window); the next arrival is then passed on (a held gesture resumes, a latched motion stays
  stopped until a command arrives).

One clean change of gesture (X+ held, then Y-) is never delayed; only a second change within the
window is, and a STOP interleaved with a motion counts like any other command.
"""

from __future__ import annotations

import logging
import math

from teleop.commands.command import Command
from teleop.errors import TeleopError

__all__ = ["CommandArbiter", "is_motion_class"]

log = logging.getLogger(__name__)


def is_motion_class(cmd: Command) -> bool:
    """Whether ``cmd`` selects the arm's motion: a jog, STOP, RETURN_TO_POSE or LOOP."""
    return cmd is not Command.NONE and not cmd.is_one_shot


class CommandArbiter:
    """Decides whether each arriving motion-class command may select the motion.

    Args:
        window_s: two switches within this [s] are a conflict; a conflict ends after one
            command alone for longer than this.
    """

    def __init__(self, window_s: float) -> None:
        if not (isinstance(window_s, (int, float)) and math.isfinite(window_s) and window_s > 0):
            raise TeleopError(f"CommandArbiter: expected window_s > 0 s, got {window_s!r}")
        self.window_s = float(window_s)
        self.reset()

    def reset(self) -> None:
        """Forget every command: no conflict."""
        self._last: Command | None = None
        self._switch_s = -math.inf
        self.conflict = False
        """Whether the last offered command was held back (see :meth:`in_conflict`)."""
        self.switches = 0
        """Switches seen since the last reset (a diagnostic)."""

    def offer(self, cmd: Command, t_s: float) -> bool:
        """Motion-class ``cmd`` arrives at ``t_s``; whether the controller may act on it.

        Raises:
            TeleopError: ``cmd`` is NONE or a one-shot command.
        """
        if not is_motion_class(cmd):
            raise TeleopError(f"CommandArbiter.offer: expected a motion command, got {cmd!r}")
        if self.conflict and t_s - self._switch_s > self.window_s:
            log.info("no change of command for %.0f ms: conflict over", self.window_s * 1e3)
            self.conflict = False
        if cmd is not self._last:
            if self._last is not None:
                self.switches += 1
                if t_s - self._switch_s <= self.window_s and not self.conflict:
                    log.warning(
                        "commands alternate faster than %.0f ms (%s after %s): stopping",
                        self.window_s * 1e3,
                        cmd.label,
                        self._last.label,
                    )
                    self.conflict = True
                self._switch_s = t_s
            self._last = cmd
        return not self.conflict

    def in_conflict(self, t_s: float) -> bool:
        """Whether motion is held back at ``t_s``: a conflict that no window without a switch
        has ended yet."""
        return self.conflict and t_s - self._switch_s <= self.window_s
