"""Tests of spotting/features.py: online and batch features agree, the window restarts, the
scaler."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spotting.errors import SpottingError
from spotting.features import N_FEATURES, FeatureExtractor, Scaler


def test_push_returns_none_until_t_minus_n_exists_then_x_t_and_x_t_minus_n():
    fe = FeatureExtractor(3)
    rows = np.arange(6 * 22, dtype=float).reshape(6, 22)
    out = [fe.push(r) for r in rows]
    assert out[:3] == [None, None, None]
    np.testing.assert_array_equal(out[3], np.concatenate([rows[3], rows[0]]))
    np.testing.assert_array_equal(out[5], np.concatenate([rows[5], rows[2]]))
    fe.reset()
    assert fe.push(rows[0]) is None


def test_lag_zero_repeats_x_t_for_snapshot_data():
    fe = FeatureExtractor(0)
    x = np.linspace(0, 1, 22)
    np.testing.assert_array_equal(fe.push(x), np.concatenate([x, x]))


@settings(max_examples=40, deadline=None)
@given(n_lag=st.integers(0, 5), n=st.integers(0, 40), cuts=st.lists(st.integers(0, 40), max_size=4))
def test_batch_equals_online_with_a_reset_at_every_segment_start(n_lag, n, cuts):
    rng = np.random.default_rng(n * 7 + n_lag)
    a = rng.normal(size=(n, 22))
    starts = sorted({c for c in cuts if c <= n})
    feats, index = FeatureExtractor(n_lag).batch(a, starts)
    fe = FeatureExtractor(n_lag)
    online, idx = [], []
    for i in range(n):
        if i in starts:
            fe.reset()
        f = fe.push(a[i])
        if f is not None:
            online.append(f)
            idx.append(i)
    assert feats.shape == (len(online), N_FEATURES)
    np.testing.assert_array_equal(index, idx)
    if online:
        np.testing.assert_array_equal(feats, np.array(online))


def test_bad_inputs_are_named():
    with pytest.raises(SpottingError, match="n_lag must be an integer >= 0"):
        FeatureExtractor(-1)
    with pytest.raises(SpottingError, match="expected 22 angles, got shape \\(21,\\)"):
        FeatureExtractor(1).push(np.zeros(21))
    with pytest.raises(SpottingError, match="expected angles of shape \\(N, 22\\)"):
        FeatureExtractor(1).batch(np.zeros((3, 20)))


def test_scaler_standardises_and_keeps_constant_features_finite():
    rng = np.random.default_rng(0)
    x = rng.normal(5.0, 3.0, (500, 44))
    x[:, 7] = 2.0
    s = Scaler.fit(x)
    z = s.transform(x)
    np.testing.assert_allclose(z.mean(0), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.delete(z.std(0), 7), 1.0, rtol=1e-12)
    assert s.gain[7] == 1.0 and np.all(z[:, 7] == 0.0)
    with pytest.raises(SpottingError, match="Scaler: expected 44 features, got 43"):
        s.transform(np.zeros(43))
