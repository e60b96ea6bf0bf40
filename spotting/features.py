"""Features of the paper (II.B): the 22 angles at t and at t−n, 44 values; and the fitted input
``Scaler``.

The feature vector is ``[x(t), x(t−n)]`` (x(t) first). ``n_lag = 0`` is allowed and gives ``[x(t),
x(t)]``, which is how snapshot data without a time axis (UC2017) is fed to the same 44-input
network.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glove.layout import N_SENSORS
from spotting.errors import SpottingError, TrainingDataError

N_FEATURES = 2 * N_SENSORS
"""44: the angles at t and at t−n."""


def _check_lag(n_lag: object) -> int:
    if isinstance(n_lag, bool) or not isinstance(n_lag, (int, np.integer)) or n_lag < 0:
        raise SpottingError(
            f"n_lag must be an integer >= 0 (samples between t and t-n), got {n_lag!r}"
        )
    return int(n_lag)


class FeatureExtractor:
    """Online and batch forming of ``[x(t), x(t−n)]``.

    Online: :meth:`push` one sample of angles at a time; it returns ``None`` until x(t−n) exists
    (the first ``n_lag`` samples after construction or :meth:`reset`). Batch: :meth:`batch` forms
    the same features for whole arrays, restarting the window at every segment start (a new
    recording).
    """

    def __init__(self, n_lag: int):
        self.n_lag = _check_lag(n_lag)
        self._ring = np.zeros((self.n_lag + 1, N_SENSORS), dtype=np.float64)
        self._out = np.empty(N_FEATURES, dtype=np.float64)
        self._count = 0

    def reset(self) -> None:
        """Forget the past: the next ``n_lag`` pushes return ``None`` again."""
        self._count = 0

    def push_view(self, angles_deg: np.ndarray) -> np.ndarray | None:
        """Like :meth:`push` but returns an internal buffer, overwritten by the next push (hot
        path)."""
        size = self.n_lag + 1
        slot = self._count % size
        self._ring[slot] = angles_deg
        self._count += 1
        if self._count <= self.n_lag:
            return None
        out = self._out
        out[:N_SENSORS] = self._ring[slot]
        out[N_SENSORS:] = self._ring[(self._count - size) % size]  # x(t - n), n = size - 1
        return out

    def push(self, angles_deg: np.ndarray) -> np.ndarray | None:
        """Add x(t) and return the (44,) feature vector, or ``None`` while x(t−n) does not exist."""
        angles = np.asarray(angles_deg, dtype=np.float64)
        if angles.shape != (N_SENSORS,):
            raise SpottingError(f"expected {N_SENSORS} angles, got shape {angles.shape}")
        out = self.push_view(angles)
        return None if out is None else out.copy()

    def batch(
        self, angles_deg: np.ndarray, segment_starts: Sequence[int] | np.ndarray = (0,)
    ) -> tuple[np.ndarray, np.ndarray]:
        """Features for every sample that has an x(t−n) in its own segment.

        Args:
            angles_deg: (N, 22) angles.
            segment_starts: first sample index of each independent segment (recording); the window
                restarts there, exactly as :meth:`reset` does online. ``0`` is implied.

        Returns:
            ``(features (M, 44), index (M,))``: ``index[i]`` is the sample (t) of row ``i``.
        """
        a = np.asarray(angles_deg, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != N_SENSORS:
            raise SpottingError(f"expected angles of shape (N, {N_SENSORS}), got {a.shape}")
        n = a.shape[0]
        starts = np.unique(np.concatenate([[0], np.asarray(segment_starts, dtype=np.int64)]))
        if starts.size and (starts.min() < 0 or starts.max() > n):
            raise SpottingError(
                f"segment_starts must lie in [0, {n}], got {np.asarray(segment_starts).tolist()}"
            )
        seg_start = np.zeros(n, dtype=np.int64)
        if n:
            seg_id = np.searchsorted(starts, np.arange(n), side="right") - 1
            seg_start = starts[seg_id]
        idx = np.arange(n)
        index = idx[idx - self.n_lag >= seg_start]
        features = np.concatenate([a[index], a[index - self.n_lag]], axis=1)
        return features, index


@dataclass(frozen=True, eq=False)
class Scaler:
    """Per-feature affine input map ``z = (x − offset) · gain``, fitted on training features.

    Standardisation (zero mean, unit spread per feature); a feature that does not vary in the
    training data keeps gain 1 so that it can never blow up at run time.
    """

    offset: np.ndarray
    gain: np.ndarray

    def __post_init__(self) -> None:
        for name in ("offset", "gain"):
            v = np.array(getattr(self, name), dtype=np.float64).reshape(-1)
            if not np.all(np.isfinite(v)):
                raise SpottingError(f"Scaler.{name} must be finite")
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if self.offset.shape != self.gain.shape:
            raise SpottingError(
                f"Scaler: offset has {self.offset.size} values but gain has {self.gain.size}"
            )

    @classmethod
    def fit(cls, features: np.ndarray, *, min_std: float = 1e-6) -> Scaler:
        """Standardise each column of ``features`` (M, F)."""
        x = np.asarray(features, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] == 0:
            raise TrainingDataError(
                f"Scaler.fit: expected a non-empty (M, F) array, got shape {x.shape}"
            )
        mean = x.mean(axis=0)
        std = x.std(axis=0)
        gain = np.where(std > min_std, 1.0 / np.where(std > min_std, std, 1.0), 1.0)
        return cls(offset=mean, gain=gain)

    @classmethod
    def identity(cls, n_features: int = N_FEATURES) -> Scaler:
        return cls(offset=np.zeros(n_features), gain=np.ones(n_features))

    @property
    def n_features(self) -> int:
        return int(self.offset.size)

    def transform(self, features: np.ndarray) -> np.ndarray:
        """Scaled copy of ``features`` (..., F)."""
        x = np.asarray(features, dtype=np.float64)
        if x.shape[-1] != self.n_features:
            raise SpottingError(f"Scaler: expected {self.n_features} features, got {x.shape[-1]}")
        return (x - self.offset) * self.gain
