"""Tests of spotting/training/trainers.py: eqs. 7–9 step by step, and the fast trainer reaching
the paper's loss."""

from __future__ import annotations

import numpy as np
import pytest

from spotting.errors import SpottingError, TrainingDataError
from spotting.mlp import MLP
from spotting.training.trainers import BackpropMode, BackpropMomentum, IRpropPlus


def _problem(seed=0, k=5, per=12):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.5, 1.5, (k, 44))
    x = np.concatenate(
        [c + 0.3 * rng.standard_normal((per, 44)) for c in centres] + [rng.uniform(-2, 2, (20, 44))]
    )
    t = np.zeros((x.shape[0], k))
    t[np.arange(k * per), np.repeat(np.arange(k), per)] = 1.0
    return x, t


def test_batch_backprop_applies_momentum_update_of_eqs_7_to_9():
    x, t = _problem()
    net = MLP(5, np.random.default_rng(1))
    ref = net.copy()
    BackpropMomentum(alpha=0.1, beta=0.1, epochs=2).fit(net, x, t, np.random.default_rng(0))
    n = x.shape[0]
    _, g1 = ref.loss_and_gradient(x, t)
    dw = -0.1 * g1 / n
    ref.params += dw
    _, g2 = ref.loss_and_gradient(x, t)
    dw = 0.1 * dw - 0.1 * g2 / n
    ref.params += dw
    np.testing.assert_allclose(net.params, ref.params, rtol=0, atol=1e-15)


def test_online_backprop_updates_after_every_pattern():
    x, t = _problem(k=2, per=3)
    x, t = x[:6], t[:6]
    net = MLP(2, np.random.default_rng(1))
    ref = net.copy()
    BackpropMomentum(epochs=1, mode=BackpropMode.ONLINE).fit(net, x, t, np.random.default_rng(5))
    dw = np.zeros(ref.n_params)
    for p in np.random.default_rng(5).permutation(6):
        _, g = ref.loss_and_gradient(x[p : p + 1], t[p : p + 1])
        dw = 0.1 * dw - 0.1 * g
        ref.params += dw
    np.testing.assert_allclose(net.params, ref.params, atol=1e-15)


def test_backprop_loss_decreases_and_report_is_complete():
    x, t = _problem()
    net = MLP(5, np.random.default_rng(2))
    rep = BackpropMomentum(epochs=2000).fit(net, x, t, np.random.default_rng(0))
    assert rep.trainer == "backprop" and rep.epochs == 2000 and rep.loss_curve.shape == (2000,)
    assert rep.final_loss < 0.25 * rep.loss_curve[0]
    assert rep.final_loss == pytest.approx(net.loss(x, t) / x.shape[0])
    assert rep.n_patterns == x.shape[0] and rep.seconds > 0


def test_fast_trainer_reaches_the_paper_trainers_10000_epoch_loss_sooner():
    fast = IRpropPlus(epochs=300)
    x, t = _problem(seed=4)
    slow = BackpropMomentum(epochs=10_000).fit(
        MLP(5, np.random.default_rng(3)), x, t, np.random.default_rng(0)
    )
    fast.target_loss = slow.final_loss
    rep = fast.fit(MLP(5, np.random.default_rng(3)), x, t, np.random.default_rng(0))
    assert rep.reached_target, (rep.final_loss, slow.final_loss)
    assert rep.epochs < 1000  # its time against the paper trainer's is the bench's (train_s)


def test_trainer_input_errors_are_named():
    net = MLP(3, np.random.default_rng(0))
    with pytest.raises(TrainingDataError, match="training targets must have shape \\(4, 3\\)"):
        IRpropPlus(epochs=1).fit(net, np.zeros((4, 44)), np.zeros((4, 2)), np.random.default_rng(0))
    with pytest.raises(TrainingDataError, match="no training patterns"):
        IRpropPlus(epochs=1).fit(net, np.zeros((0, 44)), np.zeros((0, 3)), np.random.default_rng(0))
    with pytest.raises(SpottingError, match="backprop beta \\(momentum\\) must be < 1"):
        BackpropMomentum(beta=1.0)
    with pytest.raises(SpottingError, match="backprop epochs must be a positive integer, got 0"):
        BackpropMomentum(epochs=0)
    with pytest.raises(SpottingError, match="backprop mode must be 'batch' or 'online'"):
        BackpropMomentum(mode="stochastic")
    assert BackpropMomentum(mode="online").mode is BackpropMode.ONLINE


def test_compare_trainers_starts_both_from_the_same_weights_and_stops_fast_at_backprops_loss():
    from spotting.training.trainers import compare_trainers

    x, t = _problem(seed=6)
    r = compare_trainers(x, t, seed=2, epochs=3000)
    assert (
        r["backprop"].epochs == 3000 and r["backprop"].loss_curve[0] == r["irprop+"].loss_curve[0]
    )
    assert r["irprop+"].reached_target and r["irprop+"].final_loss <= r["backprop"].final_loss
