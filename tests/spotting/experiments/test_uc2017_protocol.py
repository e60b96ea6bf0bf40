"""Tests of spotting/experiments/uc2017_protocol.py (the protocol table) and uc2017_open_set.py
(open set with thresholds from an inner LOUO), on a small synthetic UC2017-like CSV."""

from __future__ import annotations

import numpy as np
import pytest

from glove.datasets.uc2017 import default_path, load_uc2017
from spotting.errors import SpottingError
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo
from spotting.experiments.uc2017_open_set import evaluate_open_set, scores, threshold_for
from spotting.experiments.uc2017_protocol import (
    CHOSEN,
    METHODS,
    ProtocolSettings,
    evaluate_protocol,
    format_table,
)
from tests.support import uc2017_synth as _uc2017_synth

FAST = LouoSettings(ours_epochs=30, ensemble=1, configs=("ours",))
SETTINGS = ProtocolSettings(ks=(1, 3, 4), ft_epochs=10, ud_copies=2, louo=FAST)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = tmp_path_factory.mktemp("uc") / "sg24.csv"
    return load_uc2017(_uc2017_synth.write_csv(path, per_class=4))


@pytest.fixture(scope="module")
def table(synthetic):
    return evaluate_protocol(synthetic, SETTINGS)


def test_cross_user_row_is_the_ours_louo_figure(synthetic, table):
    """k = 0 is ``ours``' 24-way LOUO net, with the same seeds: the same figures."""
    louo = evaluate_louo(synthetic, FAST)["louo"]["ours"]
    row = table["cross_user"]["0"]
    assert row["accuracy"] == pytest.approx(louo["accuracy"])
    assert row["per_user"] == pytest.approx(louo["per_user"])


def test_every_method_and_k_is_scored_and_too_few_snapshots_are_skipped(table):
    for m in METHODS:
        assert sorted(table[m]) == ["1", "3", "4"]
        for k in ("1", "3"):
            r = table[m][k]
            assert set(r["per_user"]) == {"1", "2", "3"} and 0 <= r["accuracy"] <= 100
            assert r["worst_user"][1] == min(r["per_user"].values())
            assert r["n"] == 3 * 24 * (4 - int(k))  # the enrollment snapshots are not scored
        assert table[m]["4"]["accuracy"] is None  # 4 per class: nothing left to score
    assert table["details"]["skipped"] == {"1": [4], "2": [4], "3": [4]}
    assert table["chosen"] == CHOSEN
    md = format_table(table)
    assert md.count("\n") == 1 + 1 + 2 * len(METHODS)  # head, rule, k = 0, ks 1 and 3 per method


def test_enrollment_helps_on_users_with_a_shift(table):
    """The synthetic users differ by per-sensor gains and offsets and a little noise: with 3 of
    the user's own snapshots per class, fine-tuning is at least as good as the population."""
    assert table["fine_tuned"]["3"]["accuracy"] >= table["population"]["3"]["accuracy"]


def test_the_table_does_not_depend_on_worker_processes(synthetic, table):
    small = ProtocolSettings(ks=(1,), ft_epochs=5, ud_copies=1, louo=FAST)
    a = evaluate_protocol(synthetic, small)
    b = evaluate_protocol(synthetic, small, jobs=2)
    for m in ("cross_user", *METHODS):
        assert a[m] == b[m]


def test_settings_are_checked():
    with pytest.raises(SpottingError):
        ProtocolSettings(ks=())
    with pytest.raises(SpottingError):
        ProtocolSettings(mix=1.5)
    with pytest.raises(SpottingError):
        ProtocolSettings(ft_weight=0)


def test_scores_and_thresholds():
    y = np.full((2, 24), 0.1)
    y[0, 3] = 0.9  # a confident gesture
    y[1, 20] = 0.9  # a confident non-gesture
    s = scores(y)
    assert s["margin"][0] == pytest.approx(0.8) and s["margin"][1] == pytest.approx(-0.8)
    assert s["energy"][0] > 0 > s["energy"][1]
    score = np.array([0.0, 1.0, 2.0, 3.0, 0.5, 0.6, 0.7, 0.8])
    is_g = np.array([True] * 4 + [False] * 4)
    assert np.sum(score[~is_g] >= threshold_for(score, is_g, 0.0)) == 0
    assert np.sum(score[~is_g] >= threshold_for(score, is_g, 25.0)) == 1
    assert threshold_for(score, is_g, 100.0) == -np.inf


def test_open_set_thresholds_come_from_the_training_users(synthetic):
    res = evaluate_open_set(synthetic, FAST)
    for name in ("margin", "energy"):
        r = res[name]
        assert set(r["per_user"]) == {"1", "2", "3"}
        assert 0 <= r["recognised"] <= 100 and 0 <= r["false_accept"] <= 100
        fas = [p["false_accept"] for p in r["roc"]]
        recs = [p["recognised"] for p in r["roc"]]
        assert fas == sorted(fas) and recs == sorted(recs)  # the ROC is monotone
    assert res["details"]["threshold_from"].startswith("inner leave-one-user-out")


def test_open_set_needs_three_users(tmp_path):
    data = load_uc2017(_uc2017_synth.write_csv(tmp_path / "two.csv", users=(1, 2), per_class=2))
    with pytest.raises(Exception, match="at least 3 users"):
        evaluate_open_set(data, FAST)


@pytest.fixture(scope="module")
def real_table():
    """The protocol on the shipped UC2017 data at the two ks the targets name, 1 and 5 (k = 3 is
    in docs/spotting.md's table, from ``python -m spotting.experiments.uc2017_protocol``)."""
    return evaluate_protocol(load_uc2017(default_path()), ProtocolSettings(ks=(1, 5)))


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 20 target: LOUO >= 95 % at k = 0; measured 91.9 % (ours, user 1 86.5 %)",
)
def test_real_uc2017_cross_user_reaches_95_percent(real_table):
    assert real_table["cross_user"]["0"]["accuracy"] >= 95.0


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 20 target: >= 96 % at k = 1; measured 93.4 % (fine_tuned, user 1 88.0 %)",
)
def test_real_uc2017_k1_enrollment_reaches_96_percent(real_table):
    assert real_table[CHOSEN]["1"]["accuracy"] >= 96.0


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 20 target: >= 97 % at k = 5, no user below 90 %; measured 93.6 % over "
    "users 1-5 (fine_tuned, user 1 88.1 %)",
)
def test_real_uc2017_k5_enrollment_reaches_97_percent_no_user_below_90(real_table):
    r = real_table[CHOSEN]["5"]
    assert r["accuracy"] >= 97.0 and min(r["per_user"].values()) >= 90.0


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 20 target: open set >= 90 % recognised at <= 1 % accepted, threshold from the "
    "training users; measured 81.9 % at 0.9 % (margin) and 83.1 % at 1.1 % (energy), one net",
)
def test_real_uc2017_open_set_reaches_90_percent_at_1_percent():
    res = evaluate_open_set(load_uc2017(default_path()), LouoSettings(ensemble=1))
    assert any(
        res[s]["recognised"] >= 90.0 and res[s]["false_accept"] <= 1.0 for s in ("margin", "energy")
    )
