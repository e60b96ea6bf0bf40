"""Hand motion: holds with a slow sway, minimum-jerk transitions in which each finger has its own
start and end time, and rest. A :class:`MotionPlan` is a list of segments, evaluated at any sample
times in one vectorised pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from glove.errors import GloveValueError
from glove.io.recording import NO_LABEL, Phase
from glove.layout import N_SENSORS

FINGER_GROUPS: tuple[tuple[str, tuple[int, ...]], ...] = (
    ("thumb", (0, 1, 2, 3)),
    ("index", (4, 5, 6, 10)),
    ("middle", (7, 8, 9)),
    ("ring", (11, 12, 13, 14)),
    ("little", (15, 16, 17, 18)),
    ("palm_wrist", (19, 20, 21)),
)
"""Channels that move together in a transition. An abduction sensor moves with the finger it
separates from its radial neighbour: middle–index with the index, ring–middle with the ring,
    little–ring
with the little finger."""

GROUP_OF_CHANNEL: np.ndarray = np.empty(N_SENSORS, np.intp)
for _g, (_name, _chans) in enumerate(FINGER_GROUPS):
    GROUP_OF_CHANNEL[list(_chans)] = _g
GROUP_OF_CHANNEL.setflags(write=False)


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile 10τ³ − 15τ⁴ + 6τ⁵ of τ clipped to [0, 1] (zero velocity and
    acceleration at both ends)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


def finger_windows(
    finger_lag: np.ndarray, spread: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel start and end of one transition, as fractions of its duration.

    Each finger starts at ``lag + spread * U(0, 1)`` and moves for ``1 - spread``; the windows are
    then rescaled so the first finger starts at 0 and the last one stops at 1.

    Returns:
        (tau_on (22,), tau_off (22,)), with 0 <= on < off <= 1.
    """
    g = len(FINGER_GROUPS)
    on = np.asarray(finger_lag, dtype=np.float64) + spread * rng.random(g)
    off = on + (1.0 - spread)
    lo, hi = on.min(), off.max()
    on, off = (on - lo) / (hi - lo), (off - lo) / (hi - lo)
    return on[GROUP_OF_CHANNEL], off[GROUP_OF_CHANNEL]


@dataclass(frozen=True, eq=False)
class MotionPlan:
    """Segments back to back from t = 0. Segment ``j`` covers ``[t0_s[j], t1_s[j])``; channel ``c``
    moves from ``start_deg[j, c]`` to ``end_deg[j, c]`` along a minimum-jerk profile over the
    fraction ``[tau_on[j, c], tau_off[j, c]]`` of the segment."""

    t0_s: np.ndarray
    t1_s: np.ndarray
    start_deg: np.ndarray = field(repr=False)
    end_deg: np.ndarray = field(repr=False)
    tau_on: np.ndarray = field(repr=False)
    tau_off: np.ndarray = field(repr=False)
    phase: np.ndarray = field(repr=False)
    label: np.ndarray = field(repr=False)
    button: np.ndarray = field(repr=False)

    @property
    def duration_s(self) -> float:
        return float(self.t1_s[-1]) if len(self.t1_s) else 0.0

    def __len__(self) -> int:
        return int(self.t0_s.shape[0])

    def evaluate(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Postures at times ``t_s`` (N,), clamped to the plan's span.

        Returns:
            (angles (N, 22) [deg], segment index (N,)).
        """
        t_s = np.asarray(t_s, dtype=np.float64)
        seg = np.clip(np.searchsorted(self.t1_s, t_s, side="right"), 0, len(self) - 1)
        t0, t1 = self.t0_s[seg], self.t1_s[seg]
        tau = np.clip((t_s - t0) / (t1 - t0), 0.0, 1.0)[:, None]
        on, off = self.tau_on[seg], self.tau_off[seg]
        s = min_jerk((tau - on) / (off - on))
        a = self.start_deg[seg]
        return a + (self.end_deg[seg] - a) * s, seg


class MotionBuilder:
    """Builds a :class:`MotionPlan` segment by segment from an initial posture."""

    def __init__(self, posture_deg: np.ndarray) -> None:
        self._current = _posture(posture_deg)
        self._t = 0.0
        self._rows: list[tuple] = []

    @property
    def time_s(self) -> float:
        return self._t

    def hold(
        self,
        end_deg: np.ndarray,
        duration_s: float,
        phase: Phase,
        label: int = NO_LABEL,
        button: bool = False,
    ) -> None:
        """Hold the current posture for ``duration_s``, swaying smoothly to ``end_deg``."""
        end = _posture(end_deg)
        self._add(end, duration_s, np.zeros(N_SENSORS), np.ones(N_SENSORS), phase, label, button)

    def move_to(
        self,
        posture_deg: np.ndarray,
        duration_s: float,
        tau_on: np.ndarray,
        tau_off: np.ndarray,
        button: bool = False,
    ) -> None:
        """A transition to ``posture_deg`` (phase TRANSITION, no label), timed per channel."""
        on, off = np.asarray(tau_on, np.float64), np.asarray(tau_off, np.float64)
        if (
            on.shape != (N_SENSORS,)
            or off.shape != (N_SENSORS,)
            or np.any(on < 0)
            or np.any(off > 1)
            or np.any(off <= on)
        ):
            raise GloveValueError(
                "move_to: tau_on/tau_off must be 22 fractions with 0 <= on < off <= 1"
            )
        self._add(_posture(posture_deg), duration_s, on, off, Phase.TRANSITION, NO_LABEL, button)

    def _add(self, end, duration_s, on, off, phase, label, button) -> None:
        if not np.isfinite(duration_s) or duration_s <= 0:
            raise GloveValueError(
                f"motion segment {len(self._rows)}: duration must be > 0 s, got {duration_s!r}"
            )
        self._rows.append(
            (
                self._t,
                self._t + duration_s,
                self._current,
                end,
                on,
                off,
                int(phase),
                int(label),
                bool(button),
            )
        )
        self._t += duration_s
        self._current = end

    def build(self) -> MotionPlan:
        if not self._rows:
            raise GloveValueError("motion plan is empty: add at least one hold or transition")
        cols = list(zip(*self._rows, strict=True))
        return MotionPlan(
            t0_s=np.array(cols[0]),
            t1_s=np.array(cols[1]),
            start_deg=np.array(cols[2]),
            end_deg=np.array(cols[3]),
            tau_on=np.array(cols[4]),
            tau_off=np.array(cols[5]),
            phase=np.array(cols[6], np.uint8),
            label=np.array(cols[7], np.int16),
            button=np.array(cols[8], bool),
        )


def _posture(p: np.ndarray) -> np.ndarray:
    a = np.array(p, dtype=np.float64)
    if a.shape != (N_SENSORS,) or not np.all(np.isfinite(a)):
        raise GloveValueError(
            f"posture: expected {N_SENSORS} finite angles [deg], got shape {a.shape}"
        )
    return a
