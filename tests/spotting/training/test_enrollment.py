"""Tests of spotting/training/enrollment.py and population.py: the per-sensor map, folded into the
scaler, and a population spotter enrolled on a user whose glove reads differently."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from glove.io.recording import Phase
from spotting.config import SpotterConfig
from spotting.errors import TrainingDataError
from spotting.features import FeatureExtractor, Scaler
from spotting.training.enrollment import (
    SensorMap,
    demonstration_holds,
    enroll,
    fit_sensor_map,
    reference_means_of,
)
from spotting.training.population import simulate_population, train_population

GESTURES = ("G1", "G2", "G3", "G4")


@pytest.fixture(scope="module")
def population():
    sessions = simulate_population(GESTURES, n_users=2, demos=2, seed=5)
    cfg = SpotterConfig.ours(n_lag=3).replace(epochs=150, nongestures="none")
    return train_population(sessions, cfg, GESTURES), sessions


def test_folded_scaler_on_raw_readings_equals_the_scaler_on_mapped_readings():
    rng = np.random.default_rng(0)
    smap = SensorMap(rng.uniform(0.6, 1.5, 22), rng.normal(0, 10, 22))
    scaler = Scaler(rng.normal(0, 5, 44), rng.uniform(0.1, 2, 44))
    angles = rng.normal(30, 20, (50, 22))
    raw = FeatureExtractor(3).batch(angles)[0]
    mapped = FeatureExtractor(3).batch(smap.apply(angles))[0]
    np.testing.assert_allclose(
        smap.fold_into(scaler).transform(raw), scaler.transform(mapped), atol=1e-9
    )


def test_fit_sensor_map_recovers_a_gain_and_offset_from_gesture_means():
    rng = np.random.default_rng(1)
    ref = {f"G{i}": rng.uniform(0, 90, 22) for i in range(1, 11)}
    gain, off = rng.uniform(0.7, 1.4, 22), rng.normal(0, 8, 22)
    user = {g: (r - off) / gain for g, r in ref.items()}  # the user reads r = gain * u + off
    smap = fit_sensor_map(user, ref, ridge=0.0)
    np.testing.assert_allclose(smap.gain, gain, rtol=1e-9)
    np.testing.assert_allclose(smap.offset_deg, off, atol=1e-7)
    shrunk = fit_sensor_map(user, ref, ridge=1.0)
    assert np.all(np.abs(shrunk.gain - 1) <= np.abs(gain - 1) + 1e-12)


def test_fit_sensor_map_needs_two_gestures_in_common():
    with pytest.raises(TrainingDataError, match=r"at least 2 of the model's gestures, got 1 \(G1"):
        fit_sensor_map({"G1": np.zeros(22)}, {"G1": np.zeros(22), "G2": np.ones(22)})


def test_demonstration_holds_keeps_the_first_k_holds_of_each_gesture(population):
    _, sessions = population
    holds = demonstration_holds(sessions[0], 1)
    assert sorted(holds) == sorted(GESTURES) and all(len(v) == 1 for v in holds.values())
    assert all(len(v) == 2 for v in demonstration_holds(sessions[0]).values())
    with pytest.raises(TrainingDataError, match="k must be a positive integer, got 0"):
        demonstration_holds(sessions[0], 0)


def test_population_model_stores_its_reference_and_survives_a_save(population, tmp_path):
    from spotting.spotter import Spotter

    model, _ = population
    ref = reference_means_of(model)
    assert sorted(ref) == sorted(GESTURES) and all(v.shape == (22,) for v in ref.values())
    back = Spotter.load(model.save(tmp_path / "pop.npz"))
    np.testing.assert_array_equal(reference_means_of(back)["G2"], ref["G2"])


def test_enrolling_undoes_a_users_gain_and_offset(population):
    """A user whose glove reads every sensor with another gain and offset: the population spotter
    loses holds, the spotter enrolled from one demonstration per gesture recognises them again."""
    model, sessions = population
    rec = sessions[1]
    rng = np.random.default_rng(2)
    gain, off = rng.uniform(0.55, 1.9, 22), rng.normal(0, 20, 22)
    other = dataclasses.replace(rec, angles=rec.angles * gain + off, raw=None)
    feats, index = FeatureExtractor(3).batch(other.angles)
    hold = np.asarray(rec.phase)[index] == Phase.HOLD
    truth = np.array([rec.label_of(i) for i in index[hold]], dtype=object)
    enrolled, smap = enroll(model, other, 1)

    def hold_accuracy(spotter):
        return np.mean(np.array(spotter.decide(feats[hold]), dtype=object) == truth)

    # measured: 0.89 before, 1.0 after
    assert hold_accuracy(enrolled) > 0.99 and hold_accuracy(model) < 0.95
    assert enrolled.meta["enrolled"]["k"] == 1 and np.all(smap.gain > 0)
    np.testing.assert_array_equal(enrolled.net1.params, model.net1.params)


def test_enroll_refuses_a_model_without_a_reference(population):
    from spotting.spotter import Spotter

    model, sessions = population

    plain = Spotter(model.net1, model.gesture_classes, model.scaler, model.config, meta={})
    with pytest.raises(TrainingDataError, match="no enrollment reference"):
        enroll(plain, sessions[0], 1)


def test_population_with_free_moves_maps_each_users_sessions_with_that_users_map():
    sessions = simulate_population(GESTURES, n_users=2, demos=1, seed=6, free_moves=6)
    assert len(sessions) == 4 and [int(s.user[0]) for s in sessions] == [1000, 1000, 1001, 1001]
    cfg = SpotterConfig.ours(n_lag=3).replace(epochs=20, nongestures="none")
    model = train_population(sessions, cfg, GESTURES)
    assert model.meta["enrollment"]["population_users"] == 2
    assert model.meta["enrollment"]["population_sessions"] == 4
