"""What the simulated operator sees of the robot: the session's ticks, through a reaction delay."""

from __future__ import annotations

import bisect
import math
from collections import deque

import numpy as np
from numpy.typing import NDArray

from teleop.control.loop import TickState
from teleop.frames import relative_rotvec

__all__ = ["Perception"]

_SPEED_WINDOW_S = 0.05
"""Speeds are judged over the last 50 ms the operator can see."""


class Perception:
    """A buffer of :class:`~teleop.control.loop.TickState` read ``delay_s`` late.

    Args:
        delay_s: the operator's reaction delay [s].
        keep_s: how much history to keep [s].
    """

    def __init__(self, delay_s: float, keep_s: float = 3.0) -> None:
        if not (math.isfinite(delay_s) and delay_s >= 0):
            raise ValueError(f"Perception: delay_s must be >= 0 s, got {delay_s!r}")
        self.delay_s = float(delay_s)
        self.keep_s = float(keep_s)
        self._ticks: deque[TickState] = deque()
        self._times: deque[float] = deque()

    def __call__(self, tick: TickState) -> None:
        """The session's listener: one more tick."""
        self._ticks.append(tick)
        self._times.append(tick.s)
        while self._times and self._times[0] < tick.s - self.keep_s:
            self._ticks.popleft()
            self._times.popleft()

    def seen(self, now_s: float, extra_s: float = 0.0) -> TickState | None:
        """The latest tick seen at ``now_s`` (``extra_s`` further back), or None."""
        i = bisect.bisect_right(self._times, now_s - self.delay_s - extra_s + 1e-9)
        return self._ticks[i - 1] if i else None

    def velocity(self, now_s: float) -> NDArray[np.float64]:
        """The TCP velocity [m/s] the operator sees (over the last 50 ms it can see)."""
        a, b = self.seen(now_s, _SPEED_WINDOW_S), self.seen(now_s)
        if a is None or b is None or b.s <= a.s:
            return np.zeros(3)
        return (b.tcp_pos_m - a.tcp_pos_m) / (b.s - a.s)

    def angular_speed(self, now_s: float) -> float:
        """The TCP rotation speed [rad/s] the operator sees."""
        a, b = self.seen(now_s, _SPEED_WINDOW_S), self.seen(now_s)
        if a is None or b is None or b.s <= a.s:
            return 0.0
        turn = relative_rotvec(b.tcp_quat_wxyz, a.tcp_quat_wxyz)
        return float(np.linalg.norm(turn)) / (b.s - a.s)

    def commands_since(self, now_s: float, since_s: float) -> set:
        """The commands in force in the ticks seen from session time ``since_s`` on."""
        out = set()
        limit = now_s - self.delay_s + 1e-9
        for t, tick in zip(reversed(self._times), reversed(self._ticks), strict=True):
            if t > limit:
                continue
            if t < since_s:
                break
            out.add(tick.command)
        return out
