"""Sensor model: tremor band, drift, cross-coupling, noise and quantisation on the raw-byte path."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.calibration import Calibration
from glove.layout import RANGE_HI_DEG, RANGE_LO_DEG, SAMPLE_PERIOD_S, channel_index
from glove.sim.config import SimConfig
from glove.sim.sensor_model import COUPLED_ABDUCTION, cross_couple, drift_deg, sense, tremor_deg
from glove.sim.synthetic_user import SyntheticUser

MID_DEG = 0.5 * (RANGE_LO_DEG + RANGE_HI_DEG)  # far from saturation for any user
QUIET = dict(noise_std_deg=0.0, tremor_amp_deg=0.0, drift_std_deg=0.0, cross_coupling_gain=0.0)


def _user(config, seed=0):
    return SyntheticUser.random(1, np.random.default_rng(seed), config)


def test_tremor_is_a_fraction_of_a_degree_in_the_8_to_12_hz_band():
    config = SimConfig()
    user = _user(config)
    t = np.arange(20000) * SAMPLE_PERIOD_S
    x = tremor_deg(t, user, config, np.random.default_rng(1))
    assert 8.0 <= user.tremor_hz <= 12.0
    assert 0.05 < np.abs(x).max() < 1.0
    spec = np.abs(np.fft.rfft(x, axis=0)) ** 2
    f = np.fft.rfftfreq(t.size, SAMPLE_PERIOD_S)
    band = (f >= 7.0) & (f <= 13.0)
    assert spec[band].sum() / spec.sum() > 0.9


def test_drift_is_slow_and_has_the_configured_spread():
    config = SimConfig(drift_std_deg=0.5, drift_tau_s=20.0)
    t = np.arange(0, 4000, SAMPLE_PERIOD_S)
    d = drift_deg(t, config, np.random.default_rng(2))
    assert d.std() == pytest.approx(0.5, rel=0.2)
    assert np.abs(np.diff(d, axis=0)).max() < 0.05  # per 15 ms sample: slow


def test_abduction_reads_neighbouring_knuckle_flexion_and_flexion_is_untouched():
    x = np.zeros((2, 22))
    x[1, channel_index("index_mcp")] = 80.0
    x[1, channel_index("middle_mcp")] = 80.0
    y = cross_couple(x, 0.1)
    mi = channel_index("middle_index_abd")
    assert y[1, mi] == pytest.approx(8.0)
    assert y[1, channel_index("ring_middle_abd")] == pytest.approx(4.0)
    assert y[1, channel_index("little_ring_abd")] == 0.0
    abd = [a for a, _ in COUPLED_ABDUCTION]
    others = [c for c in range(22) if c not in abd]
    assert np.array_equal(y[:, others], x[:, others])
    assert np.array_equal(y[0], x[0])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-90, 120), min_size=22, max_size=22))
def test_zero_coupling_is_the_identity(angles):
    x = np.array(angles)
    assert np.array_equal(cross_couple(x, 0.0), x)


def test_without_noise_an_uncalibrated_user_reads_their_offset_quantised_on_the_default_grid():
    config = SimConfig(**QUIET)
    user = _user(config)
    true = np.tile(MID_DEG, (50, 1))
    t = np.arange(50) * SAMPLE_PERIOD_S
    raw, angles, cal = sense(true, t, user, config, np.random.default_rng(0))
    d = Calibration.default()
    assert cal == d and raw.dtype == np.uint8
    assert np.all(raw == raw[0])  # nothing moves, nothing drifts
    assert np.array_equal(angles, d.to_degrees(raw))
    expect = user.sensitivity * true[0] + user.offset_deg
    assert np.all(np.abs(angles[0] - expect) <= d.gain_deg_per_count / 2 + 1e-9)


def test_a_calibrated_user_reads_their_true_angles_within_quantisation():
    config = SimConfig(**QUIET, users_calibrated=True)
    user = _user(config)
    true = np.tile(MID_DEG, (10, 1))
    _, angles, cal = sense(
        true, np.arange(10) * SAMPLE_PERIOD_S, user, config, np.random.default_rng(0)
    )
    assert cal == user.true_calibration
    assert np.all(np.abs(angles - true) <= cal.gain_deg_per_count / 2 + 1e-9)


def test_noise_sets_the_sample_to_sample_spread():
    config = dataclasses.replace(SimConfig(**QUIET), noise_std_deg=1.0)
    user = _user(config)
    n = 20000
    _, angles, _ = sense(
        np.full((n, 22), 30.0),
        np.arange(n) * SAMPLE_PERIOD_S,
        user,
        config,
        np.random.default_rng(3),
    )
    assert np.median(angles.std(axis=0)) == pytest.approx(1.0, rel=0.1)


def test_readings_saturate_at_the_raw_byte_limits():
    config = SimConfig(**QUIET)
    user = _user(config)
    true = np.full((3, 22), 500.0)
    true[1] = -500.0
    raw, _, _ = sense(true, np.arange(3) * SAMPLE_PERIOD_S, user, config, np.random.default_rng(0))
    assert np.all(raw[0] == 255) and np.all(raw[1] == 1)
