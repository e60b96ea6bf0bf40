"""Between-user and within-user spreads of the real UC2017 CyberGlove data, and the fit of the
simulator's per-channel spreads to them.

Statistics (per class and channel, in the degrees of the *default* calibration, i.e. raw counts
times the default gain, so real and simulated uncalibrated users are compared on the same scale):

* within-user spread: the std across one user's samples of the class, averaged over users;
* between-user spread: the std across users of the user means of the class.

Each channel is summarised by the median over classes. The real data holds 62 torn records (rows
with a raw 0, the serial record terminator, all of user 1, visibly shifted by a channel or more);
they are left out. Simulated statistics are taken the same way from one snapshot (the middle sample)
per hold, with as many users and repetitions as the real data.

The fit (:func:`fit_spreads`) is analytic. First the sensor gain of each flexion channel: the real
glove reads fewer default-calibration degrees per joint degree than the default assumes (a user's
reading range over the library's joint range). Then the heavy tails of the repetitions
(:func:`fit_tails`: a share of sloppy fingers), and the per-repetition std is what remains of the
real within-user variance after the sensor terms (noise, tremor, drift, quantisation, hold sway);
the between-user variance left after the sampling error of the user means and the sensitivity term
(solved so that the median over the library's shapes matches) is split into a per-user offset
(shared by all gestures) and a per-gesture style offset in the proportion a two-way decomposition of
the real user means gives. ``python -m glove.sim.spread_fit`` rewrites ``glove/sim/data/uc2017_fit.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from glove.atomic import atomic_write
from glove.calibration import Calibration
from glove.errors import DatasetError
from glove.io.recording import Phase, Recording
from glove.layout import CHANNEL_NAMES, N_SENSORS
from glove.sim.config import SimConfig
from glove.sim.handshapes import TEST4_GESTURES, library_matrix
from glove.sim.synthetic_user import FLEX_CHANNELS

FIT_FORMAT = "glove-teleop-sim-fit"
FIT_VERSION = 1
REAL_REPS_PER_USER: tuple[int, ...] = (25, 25, 15, 10, 10, 5)
"""Samples per class of users 1-6 of the real data (before the torn rows are left out)."""
SNAPSHOT_HOLD_S = 0.6
"""Hold time of the simulated snapshot sessions [s]."""


@dataclass(frozen=True, eq=False)
class SpreadTable:
    """Per-channel spreads of a labelled set of snapshots [deg, default calibration].

    Attributes:
        within_deg: (22,) median over classes of the within-user std.
        between_deg: (22,) median over classes of the std of the user means.
        within_by_class: (K, 22).
        between_by_class: (K, 22).
        user_means: (U, K, 22) mean of each user's samples of each class.
        counts: (U, K) samples per user and class.
        range_deg: (22,) median over users of the 2nd-98th percentile range of a user's samples.
        robust_ratio: median over channels of robust std (1.4826 MAD) / std of the deviations of
            samples from their user-and-class mean (1 for a normal distribution, less for heavy
            tails).
        kurtosis: median over channels of the kurtosis of those deviations (3 for a normal one).
        louo_accuracy: accuracy of a nearest-class-mean classifier trained on the other users,
            averaged over users (how separable the classes are for an unseen user).
        source: where the snapshots came from.
    """

    within_deg: np.ndarray
    between_deg: np.ndarray
    within_by_class: np.ndarray = field(repr=False)
    between_by_class: np.ndarray = field(repr=False)
    user_means: np.ndarray = field(repr=False)
    counts: np.ndarray = field(repr=False)
    range_deg: np.ndarray = field(repr=False, default_factory=lambda: np.full(N_SENSORS, np.nan))
    robust_ratio: float = float("nan")
    kurtosis: float = float("nan")
    louo_accuracy: float = float("nan")
    source: str = ""

    @property
    def n_users(self) -> int:
        return int(self.counts.shape[0])

    @property
    def n_classes(self) -> int:
        return int(self.counts.shape[1])

    def user_common_fraction(self) -> np.ndarray:
        """(22,) share of the between-user variance that is common to all classes of a user.

        Two-way decomposition of the user means ``m[u, k] = mu[k] + a[u] + e[u, k]``:
        ``var(a) / (var(a) + var(e))``.
        """
        m = self.user_means
        u, k = m.shape[:2]
        a = m.mean(axis=1) - m.mean(axis=(0, 1))
        e = m - m.mean(axis=0, keepdims=True) - a[:, None, :]
        var_a = a.var(axis=0, ddof=1)
        var_e = (e**2).sum(axis=(0, 1)) / ((u - 1) * (k - 1))
        return var_a / np.maximum(var_a + var_e, 1e-12)


def spread_table(
    angles_deg: np.ndarray, user: np.ndarray, label: np.ndarray, source: str = ""
) -> SpreadTable:
    """Spreads of snapshots ``angles_deg`` (N, 22) with their user ids and class labels (N,).

    Every user must have at least two samples of every class.
    """
    users, classes = np.unique(user), np.unique(label)
    if users.size < 2:
        raise DatasetError(f"{source}: spreads need at least two users, got {users.size}")
    means = np.empty((users.size, classes.size, N_SENSORS))
    dev = np.empty(angles_deg.shape, dtype=np.float64)
    stds = np.empty_like(means)
    counts = np.empty((users.size, classes.size), np.int64)
    for i, u in enumerate(users):
        for j, k in enumerate(classes):
            x = angles_deg[(user == u) & (label == k)]
            if x.shape[0] < 2:
                raise DatasetError(
                    f"{source}: user {u} has {x.shape[0]} sample(s) of class {k}; expected at least 2"
                )
            means[i, j], stds[i, j], counts[i, j] = x.mean(0), x.std(0, ddof=1), x.shape[0]
            n = x.shape[0]
            dev[(user == u) & (label == k)] = (x - means[i, j]) * np.sqrt(n / (n - 1))
    within = stds.mean(axis=0)
    between = means.std(axis=0, ddof=1)
    ranges = np.median(
        [np.subtract(*np.percentile(angles_deg[user == u], [98, 2], axis=0)) for u in users], axis=0
    )
    sd = np.maximum(dev.std(axis=0), 1e-12)
    mad = 1.4826 * np.median(np.abs(dev - np.median(dev, axis=0)), axis=0)
    robust = float(np.median(mad / sd))
    kurt = float(np.median(((dev / sd) ** 4).mean(axis=0)))
    louo = []
    for i, u in enumerate(users):
        others = np.delete(means, i, axis=0).mean(axis=0)  # (K, 22) class means of the other users
        x = angles_deg[user == u]
        nearest = np.argmin(((x[:, None, :] - others[None]) ** 2).sum(-1), axis=1)
        louo.append(np.mean(classes[nearest] == label[user == u]))
    return SpreadTable(
        np.median(within, 0),
        np.median(between, 0),
        within,
        between,
        means,
        counts,
        ranges,
        robust,
        kurt,
        float(np.mean(louo)),
        source,
    )


def real_spreads(path: str | os.PathLike | None = None) -> SpreadTable:
    """Spreads of the real UC2017 data (torn records left out; see the module docstring)."""
    from glove.datasets.uc2017 import load_uc2017

    data = load_uc2017(path)
    zero_rows = (np.loadtxt(data.path, delimiter=",", skiprows=1, dtype=np.int64)[:, 2:] == 0).any(
        axis=1
    )
    if zero_rows.shape[0] != len(data):
        raise DatasetError(
            f"{data.path}: row count changed while reading ({zero_rows.shape[0]} vs {len(data)})"
        )
    keep = ~zero_rows
    angles = Calibration.default().to_degrees(data.raw[keep])
    return spread_table(
        angles,
        data.user[keep],
        data.gesture[keep],
        f"{data.path} ({int(zero_rows.sum())} torn rows left out)",
    )


def snapshot_script(reps: int, rng: np.random.Generator):
    """The 30 library gestures ``reps`` times each, in a random order, held ``SNAPSHOT_HOLD_S`` seconds."""
    from glove.sim.scripts import Script, Step

    order = np.repeat(np.arange(len(TEST4_GESTURES)), reps)
    rng.shuffle(order)
    return Script(
        "snapshots", tuple(Step(TEST4_GESTURES[k], False, SNAPSHOT_HOLD_S) for k in order)
    )


def hold_snapshots(rec: Recording) -> np.ndarray:
    """Indices of the middle sample of every hold of a recording."""
    hold = rec.phase == Phase.HOLD
    change = np.ones(len(rec), bool)
    change[1:] = (rec.phase[1:] != rec.phase[:-1]) | (rec.label[1:] != rec.label[:-1])
    starts = np.flatnonzero(change & hold)
    ends = np.append(np.flatnonzero(change)[1:], len(rec))
    ends = ends[np.searchsorted(np.flatnonzero(change), starts)]
    return (starts + ends - 1) // 2


def simulated_spreads(
    config: SimConfig | None = None,
    seed: int = 0,
    reps_per_user: tuple[int, ...] = REAL_REPS_PER_USER * 4,
) -> SpreadTable:
    """Spreads of simulated uncalibrated snapshots (raw bytes through the default calibration).

    By default four times the real data's users (24) with the same repetitions per user: six users
    give between-user figures that vary by ±30 % from one draw to the next, 24 show what the fit
    settles to.
    """
    from glove.sim.simulated import make_users, simulate_session

    config = config if config is not None else SimConfig()
    rng = np.random.default_rng(seed)
    users = make_users(len(reps_per_user), rng, config)
    default = Calibration.default()
    parts = []
    for user, reps in zip(users, reps_per_user, strict=True):
        rec = simulate_session(snapshot_script(reps, rng), user, seed=seed, config=config)
        idx = hold_snapshots(rec)
        parts.append((default.to_degrees(rec.raw[idx]), rec.user[idx], rec.label[idx]))
    angles, user, label = (np.concatenate(p) for p in zip(*parts, strict=True))
    return spread_table(angles, user, label, f"simulated (seed {seed}, {len(users)} users)")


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
    """The per-channel gain and spreads that make the simulator match ``real`` given ``base``'s other
    knobs (spreads in reading degrees, i.e. of the default calibration).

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


def format_table(real: SpreadTable, sim: SpreadTable, tolerance: float = 1.5) -> str:
    """The fitted-versus-real table (Markdown), with the ratio sim/real and a mark where it is off by
    more than ``tolerance``."""
    lines = [
        "| channel | within real | within sim | ratio | between real | between sim | ratio | range real | range sim |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    out = 0
    for c in range(N_SENSORS):
        cells = []
        for r, s in (
            (real.within_deg[c], sim.within_deg[c]),
            (real.between_deg[c], sim.between_deg[c]),
        ):
            ratio = s / r if r > 0 else float("inf")
            bad = not (1.0 / tolerance <= ratio <= tolerance)
            out += bad
            cells.append(f"{r:.2f} | {s:.2f} | {ratio:.2f}{' *' if bad else ''}")
        cells.append(f"{real.range_deg[c]:.1f} | {sim.range_deg[c]:.1f}")
        lines.append(f"| {CHANNEL_NAMES[c]} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append(
        f"Spreads in degrees of the default calibration (median over classes: real {real.n_classes} classes, "
        f"{real.n_users} users; simulated {sim.n_classes} classes, {sim.n_users} users). "
        f"{2 * N_SENSORS - out} of {2 * N_SENSORS} spread figures within a factor of {tolerance:g} (* = outside). "
        "Range: median over users of the 2nd-98th percentile range of a user's readings (real: 24 other "
        "gestures; it sets the fitted sensor gain of the flexion channels). "
        f"Tails of the within-user deviations (median over channels): robust std / std {real.robust_ratio:.2f} "
        f"real, {sim.robust_ratio:.2f} sim; kurtosis {real.kurtosis:.1f} real, {sim.kurtosis:.1f} sim (normal: 1, 3). "
        f"Nearest-class-mean accuracy for an unseen user (leave one user out): real {real.louo_accuracy:.3f} "
        f"({real.n_classes} classes), sim {sim.louo_accuracy:.3f} ({sim.n_classes} classes)."
    )
    return "\n".join(lines)


def ratios(real: SpreadTable, sim: SpreadTable) -> tuple[np.ndarray, np.ndarray]:
    """(within sim/real, between sim/real), (22,) each."""
    return sim.within_deg / real.within_deg, sim.between_deg / real.between_deg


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
