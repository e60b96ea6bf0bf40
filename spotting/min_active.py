"""``MinActiveFilter``: the paper's remedy for transition errors (III.B) — a minimum time each
gesture is active.

A gesture is reported only after the nets have decided it for ``k_on`` consecutive samples; a
reported gesture is released (to ``None``) after ``m_off`` consecutive samples that do not decide
it, or replaced at once by another gesture that has itself been decided for ``k_on`` consecutive
samples. With ``k_on = m_off = 1`` the filter is the identity.

At 15 ms per sample, ``k_on`` adds ``(k_on − 1) · 15 ms`` of latency to every command.
"""

from __future__ import annotations

import numpy as np

from spotting.errors import SpottingError


class MinActiveFilter:
    """Online debouncer of per-sample decisions (class names or ``None``).

    Args:
        k_on: consecutive samples a gesture must be decided before it is reported (≥ 1).
        m_off: consecutive samples without it before a reported gesture is released (≥ 1).
    """

    def __init__(self, k_on: int = 1, m_off: int = 1):
        for name, v in (("k_on", k_on), ("m_off", m_off)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise SpottingError(
                    f"MinActiveFilter: {name} must be an integer >= 1 (samples), got {v!r}"
                )
        self.k_on = int(k_on)
        self.m_off = int(m_off)
        self.reset()

    def reset(self) -> None:
        """Back to reporting nothing, with no history."""
        self.reported: str | None = None
        self._run_label: str | None = None
        self._run = 0
        self._miss = 0

    def update(self, decision: str | None) -> str | None:
        """Feed one per-sample decision; return what is reported for this sample."""
        if decision == self._run_label:
            self._run += 1
        else:
            self._run_label, self._run = decision, 1
        if decision is not None and decision != self.reported and self._run >= self.k_on:
            self.reported, self._miss = decision, 0
        elif self.reported is not None:
            if decision == self.reported:
                self._miss = 0
            else:
                self._miss += 1
                if self._miss >= self.m_off:
                    self.reported, self._miss = None, 0
        return self.reported

    def run(self, decisions) -> list[str | None]:
        """Filter a whole sequence from the current state (for tests and offline use)."""
        return [self.update(d) for d in decisions]
