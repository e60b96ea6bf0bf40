"""spreads and spread_fit: the statistics, the analytic fit and the shipped fit file against the
real UC2017 data."""

import json
from importlib import resources

import numpy as np
import pytest

from glove.errors import DatasetError
from glove.io.recording import Phase, Recording
from glove.layout import N_SENSORS
from glove.sim.config import SimConfig
from glove.sim.spreads import hold_snapshots, spread_table


def test_spread_table_of_an_additive_model():
    rng = np.random.default_rng(0)
    n_users, n_classes, n = 8, 12, 200
    user = np.repeat(np.arange(n_users), n_classes * n)
    label = np.tile(np.repeat(np.arange(n_classes), n), n_users)
    offset = 2.0 * rng.standard_normal((n_users, N_SENSORS))  # common to all classes of a user
    style = 1.0 * rng.standard_normal((n_users, n_classes, N_SENSORS))
    x = (
        30.0 * label[:, None]
        + offset[user]
        + style[user, label]
        + 0.5 * rng.standard_normal((user.size, N_SENSORS))
    )
    t = spread_table(x, user, label, "model")
    assert np.allclose(t.within_deg, 0.5, rtol=0.05)
    assert np.median(t.between_deg) == pytest.approx(np.sqrt(5.0), rel=0.2)
    assert np.median(t.user_common_fraction()) == pytest.approx(0.8, abs=0.12)
    assert t.louo_accuracy == 1.0 and t.kurtosis == pytest.approx(3.0, abs=0.3)


def test_spread_table_needs_two_samples_per_user_and_class():
    x = np.zeros((3, N_SENSORS))
    with pytest.raises(
        DatasetError, match="toy: user 1 has 1 sample\\(s\\) of class 0; expected at least 2"
    ):
        spread_table(x, np.array([0, 0, 1]), np.array([0, 0, 0]), "toy")
    with pytest.raises(DatasetError, match="toy: spreads need at least two users, got 1"):
        spread_table(x, np.zeros(3, int), np.zeros(3, int), "toy")


def test_hold_snapshots_are_the_middle_of_each_hold():
    phase = np.array([3, 3, 2, 1, 1, 1, 2, 2, 1, 1, 1, 1, 1, 2], np.uint8)
    label = np.array([-1, -1, -1, 0, 0, 0, -1, -1, 1, 1, 1, 1, 1, -1], np.int16)
    n = phase.size
    rec = Recording(
        t=np.arange(n) * 0.015,
        angles=np.zeros((n, 22)),
        button=np.zeros(n, bool),
        label=label,
        phase=phase,
        class_names=("A", "B"),
    )
    idx = hold_snapshots(rec)
    assert idx.tolist() == [4, 10]
    assert np.all(rec.phase[idx] == Phase.HOLD)


def test_fit_tails_recovers_a_known_mixture():
    from glove.sim.spread_fit import fit_tails
    from glove.sim.spreads import spread_table

    rng = np.random.default_rng(0)
    n_users, n_classes, n = 6, 10, 400
    user = np.repeat(np.arange(n_users), n_classes * n)
    label = np.tile(np.repeat(np.arange(n_classes), n), n_users)
    scale = np.where(rng.random((user.size, N_SENSORS)) < 0.1, 3.0, 1.0)
    x = scale * rng.standard_normal((user.size, N_SENSORS))
    p, k = fit_tails(spread_table(x, user, label, "mixture"))
    assert p == pytest.approx(0.1, abs=0.04) and k == pytest.approx(3.0, rel=0.15)


def test_shipped_fit_is_what_the_real_data_gives_with_the_current_defaults():
    from glove.sim.spread_fit import ASSUMED_FIELDS, base_config, fit_document
    from glove.sim.spreads import real_spreads

    shipped = json.loads(resources.files("glove.sim").joinpath("data/uc2017_fit.json").read_text())
    assert shipped["assumed"] == {k: getattr(SimConfig(), k) for k in ASSUMED_FIELDS}, (
        "refit: python -m glove.sim.spread_fit"
    )
    fresh = json.loads(json.dumps(fit_document(real_spreads(), base_config())))
    assert fresh == shipped


def test_simulated_spreads_are_within_a_factor_1_5_of_the_real_ones_for_most_channels():
    from glove.layout import CHANNEL_NAMES
    from glove.sim.spreads import ratios, real_spreads, simulated_spreads

    real = real_spreads()
    assert real.n_users == 6 and real.n_classes == 24
    within, between = ratios(real, simulated_spreads(seed=0))
    ok_w = (within > 1 / 1.5) & (within < 1.5)
    ok_b = (between > 1 / 1.5) & (between < 1.5)
    assert ok_w.all(), [CHANNEL_NAMES[i] for i in np.flatnonzero(~ok_w)]
    # the one known miss: the real little-DIP sensor barely responds (docs/glove-and-simulator.md)
    assert [CHANNEL_NAMES[i] for i in np.flatnonzero(~ok_b)] == ["little_dip"]
