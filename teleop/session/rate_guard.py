"""A live glove must not stream faster than its period: :class:`GloveRateGuard`.

The session's clock is the glove's (``t`` counts records), so a glove sending records twice as
often as its period says would run the simulated arm at twice real time, every jog twice as far
per wall second as the operator expects. The guard compares the two clocks on every live sample.

A sample's *offset* is its arrival's wall time minus its session time. For a glove at its period
the offset is a constant plus the sample's latency (reader thread, OS buffer), which is never
negative; for a glove faster than its period by a factor ``r`` the offset falls by ``r - 1``
seconds every second. Latency makes single offsets noisy — a descheduled reader queues samples
late, then in a burst — so the guard compares minima over windows of session time: the smallest
offset of the current window against the smallest of the previous window. A glove at its period
can make that difference at most the previous window's smallest latency; it exceeds
:data:`FAST_GLOVE_SLACK_S` only if every sample of a whole window came that late, which the
watchdog's wall-clock checks do not let pass unnoticed for long either. A glove 2x too fast is
refused within about two windows of session time (about 1.2 s of wall time); one 10 % fast is
let through (0.2 s per 2 s window, under the slack), and its effect is that 10 % of speed.

Only live sources are guarded: a replay or simulated glove is meant to run as fast as the CPU
allows. Timing logic only: the times come in as arguments, so the tests drive it on made-up
clocks.
"""

from __future__ import annotations

import math

__all__ = ["FAST_GLOVE_SLACK_S", "FAST_GLOVE_WINDOW_S", "GloveRateGuard"]

FAST_GLOVE_WINDOW_S = 2.0
"""The window of session time whose smallest offset is compared with the next window's [s]."""

FAST_GLOVE_SLACK_S = 0.25
"""How far the glove's clock may gain on the wall clock from one window to the next [s]."""


class GloveRateGuard:
    """Refuses a live glove whose sample clock runs faster than the wall clock.

    Args:
        window_s: the window of session time [s].
        slack_s: the gain of the sample clock over the wall clock, window to window, that is
            refused [s].
    """

    def __init__(
        self, window_s: float = FAST_GLOVE_WINDOW_S, slack_s: float = FAST_GLOVE_SLACK_S
    ) -> None:
        if not (
            math.isfinite(window_s) and window_s > 0 and math.isfinite(slack_s) and slack_s > 0
        ):
            raise ValueError(
                f"GloveRateGuard: expected window_s, slack_s > 0, got {window_s}, {slack_s}"
            )
        self.window_s = float(window_s)
        self.slack_s = float(slack_s)
        self._window: int | None = None
        self._min = math.inf
        self._prev_min: float | None = None
        self._first: tuple[float, float] | None = None

    def check(self, s: float, wall_s: float) -> str | None:
        """A sample at session time ``s`` [s] arrived at wall time ``wall_s`` [s]: None while
        the glove keeps its period, else why it is refused (the error of the session)."""
        if self._first is None:
            self._first = (s, wall_s)
        offset = wall_s - s
        w = int(s // self.window_s)
        if w != self._window:
            # a window skipped (a silence the session resynchronised over): nothing to compare
            prev_ok = self._window is not None and w == self._window + 1
            self._prev_min = self._min if prev_ok else None
            self._window, self._min = w, math.inf
        self._min = min(self._min, offset)
        if self._prev_min is None or self._prev_min - self._min <= self.slack_s:
            return None
        s0, wall0 = self._first
        rate = (s - s0) / (wall_s - wall0) if wall_s > wall0 else math.inf
        return (
            f"the glove streams faster than its period: its clock gained "
            f"{self._prev_min - self._min:.2f} s on the wall clock within {self.window_s:g} s "
            f"(session {s - s0:.2f} s in {wall_s - wall0:.2f} s of wall time, {rate:.2f}x); "
            f"it would run the arm faster than real time, so it is refused"
        )
