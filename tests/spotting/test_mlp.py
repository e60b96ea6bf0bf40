"""Tests of spotting/mlp.py: the eq.-1 loss, the gradient against finite differences, a stable
sigmoid."""

from __future__ import annotations

import numpy as np
import pytest

from spotting.errors import SpottingError
from spotting.mlp import MLP, sigmoid


def test_sigmoid_is_the_logistic_and_does_not_overflow():
    a = np.array([-1e6, -800.0, -3.0, 0.0, 2.5, 800.0, 1e6])
    y = sigmoid(a)  # RuntimeWarnings are errors under pytest: an exp overflow would fail here
    np.testing.assert_allclose(y[2:5], 1.0 / (1.0 + np.exp(-a[2:5])), rtol=1e-14)
    assert y[0] == 0.0 and y[-1] == 1.0 and np.all((y >= 0) & (y <= 1))


def test_loss_is_half_the_sum_of_squared_errors_over_outputs_and_patterns():
    net = MLP(3, np.random.default_rng(0), n_in=5, n_hidden=4)
    x = np.random.default_rng(1).normal(size=(7, 5))
    t = np.eye(3)[np.arange(7) % 3]
    y = net.forward(x)
    assert net.loss(x, t) == pytest.approx(0.5 * np.sum((t - y) ** 2), rel=1e-15)
    assert net.loss_and_gradient(x, t)[0] == pytest.approx(net.loss(x, t), rel=1e-15)


def test_gradient_matches_central_finite_differences():
    rng = np.random.default_rng(3)
    net = MLP(4, rng, n_in=6, n_hidden=5)
    net.params += rng.normal(0, 0.5, net.n_params)  # away from the symmetric start
    x = rng.normal(size=(9, 6))
    t = (rng.uniform(size=(9, 4)) > 0.6).astype(float)
    _, g = net.loss_and_gradient(x, t)
    eps = 1e-6
    num = np.empty_like(g)
    p0 = net.params.copy()
    for i in range(net.n_params):
        net.params[i] = p0[i] + eps
        lp = net.loss(x, t)
        net.params[i] = p0[i] - eps
        lm = net.loss(x, t)
        net.params[i] = p0[i]
        num[i] = (lp - lm) / (2 * eps)
    np.testing.assert_allclose(g, num, rtol=1e-6, atol=1e-9)


def test_paper_architecture_and_seeded_initialisation():
    a = MLP(10, np.random.default_rng(7))
    b = MLP(10, np.random.default_rng(7))
    assert (a.n_in, a.n_hidden, a.n_out) == (44, 44, 10)
    assert a.W1.shape == (44, 44) and a.W2.shape == (44, 10)
    np.testing.assert_array_equal(a.params, b.params)
    assert not np.array_equal(a.params, MLP(10, np.random.default_rng(8)).params)
    assert np.all(a.b1 == 0) and np.all(a.b2 == 0)


def test_forward_one_matches_batch_forward_and_views_share_params():
    net = MLP(5, np.random.default_rng(0))
    x = np.random.default_rng(1).normal(size=(3, 44))
    np.testing.assert_allclose(net.forward_one(x[1]), net.forward(x)[1], rtol=1e-13)
    net.params[:] = 0.0
    assert np.all(net.W1 == 0) and np.all(net.forward(x) == 0.5)


def test_arrays_round_trip_exactly_and_shapes_are_checked():
    net = MLP(3, np.random.default_rng(0))
    back = MLP.from_arrays(net.to_arrays("n"), "n")
    np.testing.assert_array_equal(back.params, net.params)
    arrays = net.to_arrays("n")
    arrays["n_b2"] = np.zeros(4)
    with pytest.raises(SpottingError, match="inconsistent n weight shapes"):
        MLP.from_arrays(arrays, "n")
    with pytest.raises(SpottingError, match="n_hidden must be a positive integer, got 0"):
        MLP(3, None, n_hidden=0)
