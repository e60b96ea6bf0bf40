"""What the jogging controller did in a tick (:class:`JogStatus`), and which status wins a tick."""

from __future__ import annotations

import enum
from collections.abc import Set

__all__ = ["FAULTS", "SEVERITY", "JogStatus", "most_severe"]


class JogStatus(enum.Enum):
    """What the controller did this tick; :data:`SEVERITY` orders the ones that are not OK."""

    OK = "OK"
    DECELERATE_SINGULARITY = "DECELERATE_SINGULARITY"
    HALT_SINGULARITY = "HALT_SINGULARITY"
    JOINT_BOUND = "JOINT_BOUND"
    COLLISION = "COLLISION"
    FENCE = "FENCE"
    TIMEOUT = "TIMEOUT"
    NOTHING_TO_GRIP = "NOTHING_TO_GRIP"
    BOX = "BOX"
    """Slowing or stopped before pressing a box that is not held (the box is named by the
    controller's ``obstacle_box``)."""
    CONFLICT = "CONFLICT"
    """Stopping or stopped: motion commands alternated within the arbitration window
    (:mod:`teleop.control.arbitration`)."""
    GLOVE_TIMEOUT = "GLOVE_TIMEOUT"
    """Fault stop: no glove sample arrived within the session's command timeout."""
    GLOVE_LOST = "GLOVE_LOST"
    """Fault stop: the glove source raised (cable pulled, glove unplugged, an error reply)."""
    INTERRUPTED = "INTERRUPTED"
    """Fault stop: the session was interrupted (Ctrl-C, SIGTERM) or failed."""


SEVERITY: tuple[JogStatus, ...] = (
    JogStatus.GLOVE_LOST,
    JogStatus.GLOVE_TIMEOUT,
    JogStatus.INTERRUPTED,
    JogStatus.HALT_SINGULARITY,
    JogStatus.JOINT_BOUND,
    JogStatus.COLLISION,
    JogStatus.BOX,
    JogStatus.CONFLICT,
    JogStatus.FENCE,
    JogStatus.DECELERATE_SINGULARITY,
    JogStatus.NOTHING_TO_GRIP,
    JogStatus.TIMEOUT,
)
"""Every status but OK, most severe first: a tick that raised several reports the first."""


FAULTS: frozenset[JogStatus] = frozenset(
    {JogStatus.GLOVE_LOST, JogStatus.GLOVE_TIMEOUT, JogStatus.INTERRUPTED}
)
"""The fault stops: latched by :meth:`~teleop.control.controller.JogController.fault_stop`, braked
at the fault deceleration, and every later command ignored."""


def most_severe(flags: Set[JogStatus]) -> JogStatus:
    """The most severe of ``flags`` by :data:`SEVERITY`; OK when there are none."""
    return next((s for s in SEVERITY if s in flags), JogStatus.OK)
