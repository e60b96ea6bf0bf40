"""``SimConfig``: every knob of the simulated glove in one frozen dataclass.

The per-channel spreads (user offset, per-gesture style, per-repetition variation) default to the
fit to the real UC2017 CyberGlove data shipped in ``glove/sim/data/uc2017_fit.json`` (made by
:mod:`glove.sim.spread_fit`); the other defaults are physiological or device figures named beside
each field. Experiments make the task easier or harder by passing their own ``SimConfig``
(``dataclasses.replace`` or :meth:`SimConfig.from_dict`).
"""

from __future__ import annotations

import dataclasses
import functools
import json
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import numpy as np

from glove.errors import GloveValueError
from glove.layout import N_SENSORS, SAMPLE_PERIOD_S
from glove.sim.motion import FINGER_GROUPS

FIT_FILE = "data/uc2017_fit.json"
"""The fitted per-channel spreads, package data of ``glove.sim``."""


@functools.cache
def fitted_spreads() -> dict[str, tuple[float, ...]]:
    """The shipped fit: ``sensor_gain``, ``user_offset_std_deg``, ``style_std_deg``,
    ``repetition_std_deg`` (22 values each)."""
    text = resources.files("glove.sim").joinpath(FIT_FILE).read_text(encoding="utf-8")
    fit = json.loads(text)["fitted"]
    return {k: tuple(float(v) for v in fit[k]) for k in _PER_CHANNEL}


_PER_CHANNEL = ("sensor_gain", "user_offset_std_deg", "style_std_deg", "repetition_std_deg")


def _fitted(name: str):
    return field(default_factory=lambda: fitted_spreads()[name])


@functools.cache
def fitted_tails() -> dict[str, float]:
    """The shipped fit of the heavy tails of the repetitions: ``repetition_outlier_prob`` and
    ``repetition_outlier_scale``."""
    text = resources.files("glove.sim").joinpath(FIT_FILE).read_text(encoding="utf-8")
    fit = json.loads(text)["fitted"]
    return {k: float(fit[k]) for k in ("repetition_outlier_prob", "repetition_outlier_scale")}


def _fitted_scalar(name: str):
    return field(default_factory=lambda: fitted_tails()[name])


@dataclass(frozen=True)
class SimConfig:
    """Difficulty knobs of the simulated glove. Angles in degrees, times in seconds.

    Glove:
        sensor_gain: (22,) mean sensor reading per joint degree, in degrees of the default
            calibration (fitted: the real glove's flexion sensors read 0.25-0.9 of what the default
            assumes).
    Users (between-user spread; all scaled by ``between_user_scale``; spreads in reading degrees):
        user_offset_std_deg: (22,) per-user sensor offset, the same for every gesture (fitted).
        user_gain_std: relative per-user, per-channel spread of sensor sensitivity.
        hand_size_std: relative spread of hand size; scales the flexion sensors' sensitivity.
        style_std_deg: (22,) per-user, per-gesture personal style offset (fitted).
        users_calibrated: when True a user's own calibration converts raw bytes back to degrees
            (removing offset, gain and hand size); when False the default calibration does, as in
            the uncalibrated UC2017 data the spreads were fitted to.
    Repetitions (within-user spread; scaled by ``within_user_scale``):
        repetition_std_deg: (22,) fresh variation of each hold of a gesture (fitted), total std.
        repetition_outlier_prob: share of (hold, finger) pairs performed sloppily (fitted to the
            heavy tails of the real within-user deviations).
        repetition_outlier_scale: how many times the core std a sloppy finger deviates (fitted); the
            core std is set so the total stays ``repetition_std_deg``.
        hold_sway_deg: std of the slow posture change over one hold.
    Sensor:
        noise_std_deg: white sensor noise.
        tremor_amp_deg: mean amplitude of physiological tremor (per channel 0.5–1.5 × this).
        tremor_hz: (lo, hi) range of a user's tremor frequency; physiological tremor is 8–12 Hz.
        tremor_phase_walk: std of the tremor phase random walk per sample [rad] (spectral width).
        drift_std_deg: stationary std of the slow sensor drift (Ornstein–Uhlenbeck).
        drift_tau_s: correlation time of the drift.
        cross_coupling_gain: reading of an abduction sensor per degree of mean flexion of the two
            neighbouring knuckles (the CyberGlove's known abduction/flexion cross-talk).
    Motion:
        transition_s: mean duration of a transition between two holds.
        transition_spread: relative std of a transition's duration.
        min_transition_s: shortest transition.
        finger_timing_spread: fraction of a transition over which fingers' start times spread (each
            finger moves for ``1 - finger_timing_spread`` of it), so intermediate postures are
            non-gestures.
        user_finger_lag_std: std of a user's habitual lag of each finger (fraction of a transition).
        finger_lag_bias: (6,) lag common to every user, per finger group of :mod:`glove.sim.motion`
            (thumb, index, middle, ring, little, palm and wrist), added to each user's habitual lag:
            a shared finger order (0 = none).
        hold_spread: relative std of a hold's duration around the script's ``hold_s``.
        min_hold_s: shortest hold.
        lead_in_s: rest before the first step of a session.
    Clock:
        period_s: nominal sample period (15 ms).
        timing_jitter_s: std of the sample-interval jitter (clipped to ±40 % of the period).
    """

    sensor_gain: tuple[float, ...] = _fitted("sensor_gain")
    user_offset_std_deg: tuple[float, ...] = _fitted("user_offset_std_deg")
    user_gain_std: float = 0.04
    hand_size_std: float = 0.04
    style_std_deg: tuple[float, ...] = _fitted("style_std_deg")
    users_calibrated: bool = False
    between_user_scale: float = 1.0
    repetition_std_deg: tuple[float, ...] = _fitted("repetition_std_deg")
    repetition_outlier_prob: float = _fitted_scalar("repetition_outlier_prob")
    repetition_outlier_scale: float = _fitted_scalar("repetition_outlier_scale")
    hold_sway_deg: float = 0.4
    within_user_scale: float = 1.0
    noise_std_deg: float = 0.15
    tremor_amp_deg: float = 0.25
    tremor_hz: tuple[float, float] = (8.0, 12.0)
    tremor_phase_walk: float = 0.05
    drift_std_deg: float = 0.3
    drift_tau_s: float = 30.0
    cross_coupling_gain: float = 0.08
    transition_s: float = 0.6
    transition_spread: float = 0.2
    min_transition_s: float = 0.2
    finger_timing_spread: float = 0.5
    user_finger_lag_std: float = 0.2
    finger_lag_bias: tuple[float, ...] = (0.0,) * len(FINGER_GROUPS)
    hold_spread: float = 0.15
    min_hold_s: float = 0.2
    lead_in_s: float = 0.5
    period_s: float = SAMPLE_PERIOD_S
    timing_jitter_s: float = 0.0003

    def __post_init__(self) -> None:
        for name in _PER_CHANNEL:
            try:
                v = np.asarray(getattr(self, name), dtype=np.float64)
            except (TypeError, ValueError):
                v = np.full(1, np.nan)
            if v.shape != (N_SENSORS,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise GloveValueError(
                    f"SimConfig.{name}: expected {N_SENSORS} finite values >= 0, got "
                    f"{getattr(self, name)!r}"
                )
            object.__setattr__(self, name, tuple(float(x) for x in v))
        if np.any(np.asarray(self.sensor_gain) <= 0):
            raise GloveValueError(
                f"SimConfig.sensor_gain: expected {N_SENSORS} values > 0, got {self.sensor_gain!r}"
            )
        try:
            bias = np.asarray(self.finger_lag_bias, dtype=np.float64)
        except (TypeError, ValueError):
            bias = np.full(1, np.nan)
        if bias.shape != (len(FINGER_GROUPS),) or not np.all(np.isfinite(bias)):
            raise GloveValueError(
                f"SimConfig.finger_lag_bias: expected {len(FINGER_GROUPS)} finite numbers (one per "
                f"finger group), got {self.finger_lag_bias!r}"
            )
        object.__setattr__(self, "finger_lag_bias", tuple(float(x) for x in bias))
        for f in dataclasses.fields(self):
            if f.name in _PER_CHANNEL or f.name in (
                "tremor_hz",
                "users_calibrated",
                "finger_lag_bias",
            ):
                continue
            v = getattr(self, f.name)
            if (
                not isinstance(v, (int, float))
                or isinstance(v, bool)
                or not np.isfinite(v)
                or v < 0
            ):
                raise GloveValueError(
                    f"SimConfig.{f.name}: expected a finite number >= 0, got {v!r}"
                )
        for name in ("period_s", "transition_s", "min_transition_s", "min_hold_s", "drift_tau_s"):
            if getattr(self, name) <= 0:
                raise GloveValueError(
                    f"SimConfig.{name}: expected a positive number of seconds, got "
                    f"{getattr(self, name)!r}"
                )
        if not self.repetition_outlier_prob <= 1:
            raise GloveValueError(
                "SimConfig.repetition_outlier_prob: expected a probability in [0, 1], got "
                f"{self.repetition_outlier_prob!r}"
            )
        if not self.repetition_outlier_scale >= 1:
            raise GloveValueError(
                "SimConfig.repetition_outlier_scale: expected a factor >= 1, got "
                f"{self.repetition_outlier_scale!r}"
            )
        if not self.finger_timing_spread < 1:
            raise GloveValueError(
                "SimConfig.finger_timing_spread: expected a fraction in [0, 1), got "
                f"{self.finger_timing_spread!r}"
            )
        if not isinstance(self.users_calibrated, bool):
            raise GloveValueError(
                f"SimConfig.users_calibrated: expected true or false, got {self.users_calibrated!r}"
            )
        try:
            lo_hi = tuple(float(x) for x in self.tremor_hz)
        except (TypeError, ValueError):
            lo_hi = ()
        if len(lo_hi) != 2 or not 0 < lo_hi[0] <= lo_hi[1] < 0.5 / self.period_s:
            raise GloveValueError(
                "SimConfig.tremor_hz: expected (lo, hi) with 0 < lo <= hi < "
                f"{0.5 / self.period_s:g} Hz (Nyquist), got {self.tremor_hz!r}"
            )
        object.__setattr__(self, "tremor_hz", lo_hi)

    def to_dict(self) -> dict:
        """JSON-serialisable form (tuples become lists)."""
        return {
            f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
            for f in dataclasses.fields(self)
        }

    @classmethod
    def from_dict(
        cls, d: object, where: str = "SimConfig", base: SimConfig | None = None
    ) -> SimConfig:
        """A config from ``base`` (the defaults when ``None``) with the fields of ``d`` replaced.

        Raises:
            GloveValueError: ``d`` is not an object or names an unknown field (the valid names are
                listed).
        """
        if not isinstance(d, dict):
            raise GloveValueError(
                f"{where}: expected a JSON object of SimConfig fields, got {type(d).__name__}"
            )
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = [k for k in d if k not in names]
        if unknown:
            raise GloveValueError(
                f"{where}: unknown SimConfig field(s) {unknown}; valid fields: {', '.join(names)}"
            )
        vals: dict[str, Any] = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()}
        for k, v in vals.items():
            if k == "users_calibrated":
                continue
            if (
                isinstance(v, tuple)
                and k not in _PER_CHANNEL
                and k not in ("tremor_hz", "finger_lag_bias")
            ):
                raise GloveValueError(f"{where}: field {k!r} expects a number, got a list")
            if isinstance(v, str):
                raise GloveValueError(f"{where}: field {k!r} expects a number, got {v!r}")
        try:
            return dataclasses.replace(base or cls(), **vals)
        except (TypeError, ValueError) as exc:  # GloveValueError is a ValueError
            raise GloveValueError(f"{where}: {exc}") from None
