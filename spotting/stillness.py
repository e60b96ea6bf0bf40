"""``StillnessGate``: a held gesture is a still hand, so nothing is accepted while the hand moves.

The hand's speed at sample t is the joint-angle displacement over the last ``window`` samples per
second of sample clock, ``‖x(t) − x(t−w)‖ / (t − t_{t−w})`` [deg/s] over the 22 angles. The gate
passes a sample when that speed is at most ``max_speed_deg_s``; while fewer than ``window + 1``
samples have been seen since a reset it passes nothing (no speed is known yet, as the feature
window of :class:`~spotting.features.FeatureExtractor` is not ready either).

Why: the insertions that remain in ``ours`` are reports made while the hand *passes through*
another gesture's shape on its way between two holds (G5→G6 passes G7); there the shape is right
but the hand is moving. The threshold is fitted on the training holds (:func:`fit_max_speed`).

The comparison is done on squares, ``Σ d² ≤ (v_max · Δt)²``, in the same operations for one
sample (:meth:`StillnessGate.update`) and for a whole stream (:func:`still_mask`), so the online
and batch paths give bit-identical decisions.
"""

from __future__ import annotations

import numpy as np

from glove.layout import N_SENSORS
from spotting.errors import SpottingError, TrainingDataError

FIT_QUANTILE = 95.0
"""The percentile of the training holds' speeds that :func:`fit_max_speed` scales."""


def _check(window: object, max_speed_deg_s: object) -> tuple[int, float]:
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
        raise SpottingError(f"StillnessGate: window must be an integer >= 1, got {window!r}")
    if isinstance(max_speed_deg_s, bool) or not isinstance(max_speed_deg_s, (int, float)):
        raise SpottingError(
            f"StillnessGate: max_speed_deg_s must be a number, got {max_speed_deg_s!r}"
        )
    if not (np.isfinite(max_speed_deg_s) and max_speed_deg_s > 0):
        raise SpottingError(
            f"StillnessGate: max_speed_deg_s must be finite and > 0, got {max_speed_deg_s!r}"
        )
    return int(window), float(max_speed_deg_s)


class StillnessGate:
    """Online test "is the hand still?", one sample at a time.

    Args:
        window: w, the samples over which the displacement is taken (≥ 1).
        max_speed_deg_s: the highest speed [deg/s] at which the hand counts as still (> 0).
    """

    def __init__(self, window: int, max_speed_deg_s: float):
        self.window, self.max_speed_deg_s = _check(window, max_speed_deg_s)
        self._angles = np.zeros((self.window + 1, N_SENSORS))
        self._t = np.zeros(self.window + 1)
        self._d = np.empty(N_SENSORS)
        self._count = 0

    def reset(self) -> None:
        """Forget the past: the next ``window`` samples do not pass."""
        self._count = 0

    def update(self, t: float, angles_deg: np.ndarray) -> bool:
        """Add the sample at ``t`` [s]; whether the hand is still at it."""
        size = self.window + 1
        slot = self._count % size
        self._angles[slot] = angles_deg
        self._t[slot] = t
        self._count += 1
        if self._count < size:
            return False
        old = (self._count - size) % size  # the sample w steps back
        d = np.subtract(self._angles[slot], self._angles[old], out=self._d)
        d *= d
        reach = self.max_speed_deg_s * (self._t[slot] - self._t[old])
        return bool(d.sum() <= reach * reach)


def still_mask(
    t: np.ndarray, angles_deg: np.ndarray, window: int, max_speed_deg_s: float
) -> np.ndarray:
    """(N,) bool: :meth:`StillnessGate.update` of every sample of one stream, from a reset."""
    window, v = _check(window, max_speed_deg_s)
    t = np.asarray(t, dtype=np.float64)
    a = np.asarray(angles_deg, dtype=np.float64)
    out = np.zeros(t.shape[0], dtype=bool)
    if t.shape[0] > window:
        d = a[window:] - a[:-window]
        d *= d
        reach = v * (t[window:] - t[:-window])
        out[window:] = d.sum(axis=1) <= reach * reach
    return out


def speeds_deg_s(t: np.ndarray, angles_deg: np.ndarray, window: int) -> np.ndarray:
    """(N,) hand speed [deg/s] over ``window`` samples; NaN for the first ``window`` samples."""
    t = np.asarray(t, dtype=np.float64)
    a = np.asarray(angles_deg, dtype=np.float64)
    out = np.full(t.shape[0], np.nan)
    if t.shape[0] > window:
        dt = np.maximum(t[window:] - t[:-window], 1e-12)
        out[window:] = np.linalg.norm(a[window:] - a[:-window], axis=1) / dt
    return out


def fit_max_speed(hold_speeds_deg_s: np.ndarray, scale: float) -> float:
    """The gate's threshold: ``scale`` × the :data:`FIT_QUANTILE` percentile of the speeds measured
    on the training holds (``scale`` > 1 leaves room for a user who holds less still at run time).

    Raises:
        TrainingDataError: no finite hold speed to fit on.
    """
    s = np.asarray(hold_speeds_deg_s, dtype=np.float64)
    s = s[np.isfinite(s)]
    if s.size == 0:
        raise TrainingDataError("stillness gate: no hold samples to fit the speed threshold on")
    return float(max(scale * np.percentile(s, FIT_QUANTILE), 1e-6))
