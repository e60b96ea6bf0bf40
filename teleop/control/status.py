"""What the jogging controller did in a tick (:class:`JogStatus`), and which status wins a tick."""

from __future__ import annotations

import enum
from collections.abc import Set

__all__ = ["SEVERITY", "JogStatus", "most_severe"]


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


SEVERITY: tuple[JogStatus, ...] = (
    JogStatus.HALT_SINGULARITY,
    JogStatus.JOINT_BOUND,
    JogStatus.COLLISION,
    JogStatus.FENCE,
    JogStatus.DECELERATE_SINGULARITY,
    JogStatus.NOTHING_TO_GRIP,
    JogStatus.TIMEOUT,
)
"""Every status but OK, most severe first: a tick that raised several reports the first."""


def most_severe(flags: Set[JogStatus]) -> JogStatus:
    """The most severe of ``flags`` by :data:`SEVERITY`; OK when there are none."""
    return next((s for s in SEVERITY if s in flags), JogStatus.OK)
