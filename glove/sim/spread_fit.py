"""The fit of the simulator's per-channel spreads to the real UC2017 spreads
(:mod:`glove.sim.spreads`).

The fit (:func:`fit_spreads`) is analytic. First the sensor gain of each flexion channel: the real
glove reads fewer default-calibration degrees per joint degree than the default assumes (a user's
reading range over the library's joint range). Then the heavy tails of the repetitions
(:func:`fit_tails`: a share of sloppy fingers), and the per-repetition std is what remains of the
real within-user variance after the sensor terms (noise, tremor, drift, quantisation, hold sway);
the between-user variance left after the sampling error of the user means and the sensitivity term
(solved so that the median over the library's shapes matches) is split into a per-user offset
(shared by all gestures) and a per-gesture style offset in the proportion a two-way decomposition
of the real user means gives. ``python -m glove.sim.spread_fit`` rewrites
``glove/sim/data/uc2017_fit.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from glove.atomic import atomic_write
from glove.calibration import Calibration
from glove.layout import CHANNEL_NAMES, N_SENSORS
from glove.sim.config import SimConfig
from glove.sim.handshapes import library_matrix
from glove.sim.spreads import SpreadTable, real_spreads
from glove.sim.synthetic_user import FLEX_CHANNELS

FIT_FORMAT = "glove-teleop-sim-fit"
FIT_VERSION = 1

GAIN_LIMITS = (0.25, 1.0)
"""Bounds of the fitted sensor gain of a flexion channel."""


def fit_sensor_gain(real: SpreadTable) -> np.ndarray:
    """(22,) mean reading per joint degree: for the flexion channels, the real users' reading range
    (2nd-98th percentile, default-calibration degrees) over the library's range of that joint (both
    span a fist and an open hand), clipped to :data:`GAIN_LIMITS`; 1 for the other channels, whose
    range depends more on which gestures a set holds than on the sensor."""
    lib = library_matrix()
    span = lib.max(axis=0) - lib.min(axis=0)
    ratio = real.range_deg / np.where(span > 0, span, 1.0)
    return np.where(FLEX_CHANNELS & (span > 0), np.clip(ratio, *GAIN_LIMITS), 1.0)


def fit_tails(real: SpreadTable) -> tuple[float, float]:
    """(outlier probability p, outlier scale k) of a two-scale normal mixture whose robust-std/std
    ratio r and kurtosis K match the real deviations: with A = 1/r² = 1 - p + p k²,
    K A² / 3 = 1 + (A - 1)(k² + 1) gives k, then p = (A - 1) / (k² - 1). The MAD is taken as the
    core std, a good approximation for p below about 0.2."""
    a = 1.0 / real.robust_ratio**2
    if a <= 1.0 or real.kurtosis <= 3.0:
        return 0.0, 1.0
    k2 = (real.kurtosis * a * a / 3.0 - 1.0) / (a - 1.0) - 1.0
    k2 = max(k2, 1.0 + 1e-9)
    return float(min((a - 1.0) / (k2 - 1.0), 1.0)), float(np.sqrt(k2))


def fit_spreads(real: SpreadTable, base: SimConfig) -> dict:
    """The per-channel gain and spreads that make the simulator match ``real`` given ``base``'s
    other knobs (spreads in reading degrees, i.e. of the default calibration).

    Returns:
        ``{"sensor_gain", "user_offset_std_deg", "style_std_deg", "repetition_std_deg"}`` (22 floats
        each) plus ``"floored"``: the channels where a variance came out negative and was floored.
    """
    gain = fit_sensor_gain(real)
    w2, b2 = real.within_deg**2, real.between_deg**2
    quant = Calibration.default().gain_deg_per_count ** 2 / 12.0
    sensor = (
        base.noise_std_deg**2
        + base.drift_std_deg**2
        + quant
        + gain**2
        * (
            base.tremor_amp_deg**2 * 13.0 / 24.0  # E[(amp U(0.5, 1.5))^2] / 2
            + (base.within_user_scale * base.hold_sway_deg) ** 2 / 4.0
        )
    )  # mid-hold: half the sway
    rep2 = w2 - sensor
    floor_rep = rep2 < (0.25 * real.within_deg) ** 2
    rep2 = np.where(floor_rep, (0.25 * real.within_deg) ** 2, rep2)
    mean_inv_n = float(np.mean(1.0 / real.counts))
    var_s = base.user_gain_std**2 + np.where(FLEX_CHANNELS, base.hand_size_std**2, 0.0)
    gain2 = (
        var_s * (gain * library_matrix()) ** 2
    )  # (K, 22): the sensitivity spread times each shape's reading
    rest = np.empty(N_SENSORS)
    for c in range(N_SENSORS):  # solve median_k sqrt(rest + W^2/n + gain2[k]) = B for rest >= 0

        def median_b(r: float, c: int = c) -> float:
            return float(np.median(np.sqrt(r + mean_inv_n * w2[c] + gain2[:, c])))

        lo, hi = 0.0, float(b2[c])
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if median_b(mid) < real.between_deg[c] else (lo, mid)
        rest[c] = 0.5 * (lo + hi)
    floor_b = rest < (0.1 * real.between_deg) ** 2
    rest = np.where(floor_b, (0.1 * real.between_deg) ** 2, rest)
    f = real.user_common_fraction()
    r6 = lambda v: [round(float(x), 6) for x in v]  # noqa: E731
    p_out, k_out = fit_tails(real)
    return {
        "repetition_outlier_prob": round(p_out, 6),
        "repetition_outlier_scale": round(k_out, 6),
        "sensor_gain": r6(gain),
        "user_offset_std_deg": r6(np.sqrt(f * rest)),
        "style_std_deg": r6(np.sqrt((1.0 - f) * rest)),
        "repetition_std_deg": r6(np.sqrt(rep2)),
        "floored": {
            "repetition": [CHANNEL_NAMES[i] for i in np.flatnonzero(floor_rep)],
            "between": [CHANNEL_NAMES[i] for i in np.flatnonzero(floor_b)],
        },
    }


ASSUMED_FIELDS = (
    "noise_std_deg",
    "drift_std_deg",
    "tremor_amp_deg",
    "hold_sway_deg",
    "within_user_scale",
    "user_gain_std",
    "hand_size_std",
)
"""The SimConfig fields the fit depends on; the shipped fit records their values."""


def base_config() -> SimConfig:
    """The default SimConfig with the fitted fields zeroed (usable before any fit exists)."""
    zeros = (0.0,) * N_SENSORS
    return SimConfig(
        sensor_gain=(1.0,) * N_SENSORS,
        user_offset_std_deg=zeros,
        style_std_deg=zeros,
        repetition_std_deg=zeros,
        repetition_outlier_prob=0.0,
        repetition_outlier_scale=1.0,
    )


def fit_document(real: SpreadTable, base: SimConfig) -> dict:
    """The JSON document of ``glove/sim/data/uc2017_fit.json``."""
    fit = fit_spreads(real, base)
    floored = fit.pop("floored")
    return {
        "format": FIT_FORMAT,
        "version": FIT_VERSION,
        "data": "UC2017 SG24, users 1-6 (glove/datasets/data/uc2017/sg24_users1-6.csv)",
        "method": "glove.sim.spread_fit (module docstring)",
        "channels": list(CHANNEL_NAMES),
        "assumed": {k: getattr(base, k) for k in ASSUMED_FIELDS},
        "real": {
            "within_deg": [round(float(x), 6) for x in real.within_deg],
            "between_deg": [round(float(x), 6) for x in real.between_deg],
            "range_deg": [round(float(x), 6) for x in real.range_deg],
            "robust_ratio": round(real.robust_ratio, 6),
            "kurtosis": round(real.kurtosis, 6),
            "user_common_fraction": [round(float(x), 6) for x in real.user_common_fraction()],
        },
        "floored": floored,
        "fitted": fit,
    }


def main(argv: list[str] | None = None) -> int:
    """Refit and rewrite the shipped fit file (atomically)."""
    p = argparse.ArgumentParser(prog="python -m glove.sim.spread_fit", description=main.__doc__)
    p.add_argument(
        "--data",
        type=Path,
        default=None,
        help="UC2017 CSV (default: glove.datasets.uc2017.default_path())",
    )
    p.add_argument("--out", type=Path, default=Path(__file__).with_name("data") / "uc2017_fit.json")
    args = p.parse_args(argv)
    doc = fit_document(real_spreads(args.data), base_config())
    with atomic_write(args.out, "w", encoding="utf-8") as f:
        f.write(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
