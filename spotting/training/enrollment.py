"""Enrollment: adapt a population spotter to a new person from ``k`` demonstrations per gesture.

Method (chosen by measurement, see :mod:`spotting.experiments.enrollment_study`): a **per-sensor
affine re-calibration**. Simulated (and real) users differ mostly in how the glove reads their
hand: each sensor's gain (hand size, fit) and offset. From the user's ``k`` demonstrations the mean
reading of every gesture hold, u_g (22,), is compared with the population's mean reading of the same
gesture, r_g (stored in the population model's ``meta["enrollment"]``). Per sensor s, a line
r ≈ a_s u + b_s is fitted by least squares over the gestures, with a_s shrunk towards 1 (``ridge``)
and clamped to [``GAIN_RANGE``]: sensors whose reading hardly changes between gestures carry no
information about their gain. The map is then folded into the spotter's input :class:`Scaler`
(features are the angles at t and t−n, so an affine map of the angles is an affine map of the
features): the enrolled spotter is an ordinary spotter file, with the same nets and a new scaler.

The population model itself is trained on users mapped the same way onto the population's mean
(:mod:`spotting.training.population`), so its nets see the hand shapes with the gain and offset of
each user taken out.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glove.io.recording import Phase, Recording
from glove.layout import N_SENSORS
from spotting.errors import TrainingDataError
from spotting.features import Scaler
from spotting.spotter import Spotter

log = logging.getLogger(__name__)

GAIN_RANGE = (0.5, 2.0)
"""The per-sensor gain a user's map may have (a reading at half or twice the population's)."""

DEFAULT_RIDGE = 0.1
"""Shrinkage of each sensor's gain towards 1, relative to the spread of its gesture means."""

HOLD_CORE = 0.5
"""The central fraction of each hold whose readings make its mean (the ends are still moving)."""


@dataclass(frozen=True, eq=False)
class SensorMap:
    """A per-sensor affine map of glove readings: ``reading' = gain · reading + offset_deg``.

    Attributes:
        gain: (22,) per-sensor gains (> 0). offset_deg: (22,) offsets [deg].
    """

    gain: np.ndarray
    offset_deg: np.ndarray

    def __post_init__(self) -> None:
        for name in ("gain", "offset_deg"):
            v = np.array(getattr(self, name), dtype=np.float64).reshape(-1)
            if v.shape != (N_SENSORS,) or not np.all(np.isfinite(v)):
                raise TrainingDataError(
                    f"SensorMap.{name}: expected {N_SENSORS} finite values, got shape {v.shape}"
                )
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if np.any(self.gain <= 0):
            raise TrainingDataError("SensorMap.gain: every gain must be > 0")

    @classmethod
    def identity(cls) -> SensorMap:
        return cls(np.ones(N_SENSORS), np.zeros(N_SENSORS))

    def apply(self, angles_deg: np.ndarray) -> np.ndarray:
        """Mapped copy of readings (..., 22)."""
        return np.asarray(angles_deg, dtype=np.float64) * self.gain + self.offset_deg

    def fold_into(self, scaler: Scaler) -> Scaler:
        """The scaler that, on raw readings, gives what ``scaler`` gives on mapped readings.

        ``(a x + b − offset) · gain = (x − (offset − b) / a) · (a · gain)``, per feature, where the
        features are the 22 angles at t followed by the 22 at t − n.
        """
        reps = scaler.n_features // N_SENSORS
        if reps * N_SENSORS != scaler.n_features:
            raise TrainingDataError(
                f"SensorMap.fold_into: the scaler maps {scaler.n_features} features, "
                f"expected a multiple of {N_SENSORS}"
            )
        a = np.tile(self.gain, reps)
        b = np.tile(self.offset_deg, reps)
        return Scaler(offset=(scaler.offset - b) / a, gain=scaler.gain * a)

    def apply_to_recording(self, rec: Recording) -> Recording:
        """``rec`` with mapped angles (raw bytes dropped: they no longer match)."""
        return dataclasses.replace(rec, angles=self.apply(rec.angles), raw=None)

    def to_dict(self) -> dict:
        return {"gain": self.gain.tolist(), "offset_deg": self.offset_deg.tolist()}


def demonstration_holds(rec: Recording, k: int | None = None) -> dict[str, list[np.ndarray]]:
    """Class name → the readings (M, 22) of the core of each of its first ``k`` holds (all if None).

    A hold is a run of samples with one class label and phase HOLD; its central :data:`HOLD_CORE`
    fraction is kept.
    """
    if k is not None and (isinstance(k, bool) or not isinstance(k, int) or k < 1):
        raise TrainingDataError(f"enrollment: k must be a positive integer, got {k!r}")
    label = np.asarray(rec.label)
    hold = (np.asarray(rec.phase) == Phase.HOLD) & (label >= 0)
    out: dict[str, list[np.ndarray]] = {}
    i, n = 0, len(rec)
    while i < n:
        if not hold[i]:
            i += 1
            continue
        j = i
        while j < n and hold[j] and label[j] == label[i]:
            j += 1
        name = rec.class_names[int(label[i])]
        runs = out.setdefault(name, [])
        if k is None or len(runs) < k:
            m = j - i
            lo = i + int(m * (1 - HOLD_CORE) / 2)
            hi = max(lo + 1, j - int(m * (1 - HOLD_CORE) / 2))
            runs.append(np.asarray(rec.angles[lo:hi], dtype=np.float64))
        i = j
    return out


def hold_means(
    recordings: Sequence[Recording], classes: Sequence[str], k: int | None = None
) -> dict[str, np.ndarray]:
    """Class → mean reading (22,) over the cores of its first ``k`` holds in each recording."""
    acc: dict[str, list[np.ndarray]] = {}
    for rec in recordings:
        for name, runs in demonstration_holds(rec, k).items():
            if name in classes:
                acc.setdefault(name, []).extend(runs)
    return {c: np.concatenate(acc[c]).mean(axis=0) for c in classes if c in acc}


def fit_sensor_map(
    user_means: dict[str, np.ndarray],
    reference_means: dict[str, np.ndarray],
    *,
    ridge: float = DEFAULT_RIDGE,
) -> SensorMap:
    """The per-sensor map taking the user's gesture means onto the reference's (least squares).

    Raises:
        TrainingDataError: fewer than two gestures in common (a line needs two points).
    """
    common = [c for c in reference_means if c in user_means]
    if len(common) < 2:
        raise TrainingDataError(
            f"enrollment needs demonstrations of at least 2 of the model's gestures, got "
            f"{len(common)} ({', '.join(common) or 'none'}; the model knows "
            f"{', '.join(reference_means)})"
        )
    u = np.stack([user_means[c] for c in common])
    r = np.stack([np.asarray(reference_means[c], dtype=np.float64) for c in common])
    du = u - u.mean(axis=0)
    dr = r - r.mean(axis=0)
    suu = np.sum(du * du, axis=0)
    sur = np.sum(du * dr, axis=0)
    # ridge towards gain 1: minimise Σ (a du − dr)² + ridge · suu · (a − 1)²
    a = (sur + ridge * suu) / np.maximum((1.0 + ridge) * suu, 1e-12)
    a = np.where(suu > 1e-9, a, 1.0)
    a = np.clip(a, *GAIN_RANGE)
    b = r.mean(axis=0) - a * u.mean(axis=0)
    return SensorMap(a, b)


def reference_means_of(model: Spotter) -> dict[str, np.ndarray]:
    """The population's gesture means stored in ``model.meta["enrollment"]``."""
    enr = model.meta.get("enrollment")
    if not isinstance(enr, dict) or not isinstance(enr.get("hold_means_deg"), dict):
        raise TrainingDataError(
            "the model has no enrollment reference (meta['enrollment']['hold_means_deg']); "
            "build one with spotting.training.population.train_population"
        )
    return {str(c): np.asarray(v, dtype=np.float64) for c, v in enr["hold_means_deg"].items()}


def enroll(
    model: Spotter, data: Recording, k: int | None = None, *, ridge: float | None = None
) -> tuple[Spotter, SensorMap]:
    """Adapt population spotter ``model`` to the user of ``data`` from their first ``k`` holds
    of every gesture (all when ``None``). Returns the enrolled spotter and the map fitted."""
    ref = reference_means_of(model)
    enr = dict(model.meta.get("enrollment", {}))
    ridge = float(enr.get("ridge", DEFAULT_RIDGE)) if ridge is None else float(ridge)
    means = hold_means([data], list(ref), k)
    smap = fit_sensor_map(means, ref, ridge=ridge)
    meta = dict(model.meta)
    meta["enrolled"] = {
        "k": k,
        "gestures": sorted(means),
        "ridge": ridge,
        "sensor_map": smap.to_dict(),
        "source": data.source,
    }
    spotter = Spotter(
        model.net1,
        model.gesture_classes,
        smap.fold_into(model.scaler),
        model.config,
        model.net2,
        model.nongesture_classes,
        meta=meta,
    )
    log.info("enrolled from %d gestures (k=%s)", len(means), k)
    return spotter, smap
