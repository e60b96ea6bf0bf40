"""Tests of spotting/experiments/uc2017_louo.py: the LOUO protocol, its JSON keys, per-user
standardisation."""

from __future__ import annotations

import numpy as np
import pytest

from glove.datasets.uc2017 import default_path, load_uc2017
from spotting.errors import SpottingError, TrainingDataError
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo, per_user_standardise
from tests.support import uc2017_synth as _uc2017_synth

QUICK = LouoSettings(paper_epochs=1500, ours_epochs=80, ensemble=1)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return load_uc2017(_uc2017_synth.write_csv(tmp_path_factory.mktemp("uc") / "sg24.csv"))


@pytest.fixture(scope="module")
def result(synthetic):
    return evaluate_louo(synthetic, QUICK)


def test_json_has_the_issues_keys_in_percent(result):
    louo = result["louo"]
    assert set(louo) == {"paper", "ours", "open_set"}
    for c in ("paper", "ours"):
        assert set(louo[c]) == {"accuracy", "per_user"} and set(louo[c]["per_user"]) == {
            "1",
            "2",
            "3",
        }
        assert all(0.0 <= v <= 100.0 for v in [louo[c]["accuracy"], *louo[c]["per_user"].values()])
        assert set(louo["open_set"][c]) == {"recognised", "false_accept"}
    # pooled accuracy is the snapshot-weighted mean of the users' (equal sizes here)
    assert louo["ours"]["accuracy"] == pytest.approx(
        np.mean(list(louo["ours"]["per_user"].values()))
    )
    assert (
        result["details"]["users"] == [1, 2, 3] and result["details"]["n_snapshots"] == 3 * 24 * 4
    )


def test_per_user_standardisation_undoes_user_offsets(result):
    louo = result["louo"]
    assert louo["ours"]["accuracy"] >= 95.0
    assert (
        louo["open_set"]["ours"]["recognised"] >= 90.0
        and louo["open_set"]["ours"]["false_accept"] <= 10.0
    )
    assert louo["ours"]["accuracy"] > louo["paper"]["accuracy"]


def untimed(details: dict) -> dict:
    """``details`` without its measured times."""
    return {k: v for k, v in details.items() if k != "seconds"}


def test_worker_processes_give_the_serial_figures_bit_for_bit(synthetic, result):
    """One job per (configuration, held-out user), each seeding its nets from its net indices:
    the same floats whatever runs them. Progress: once per finished job."""
    notes: list[str] = []
    pooled = evaluate_louo(synthetic, QUICK, jobs=2, progress=notes.append)
    assert pooled["louo"] == result["louo"]
    assert untimed(pooled["details"]) == untimed(result["details"])
    assert set(pooled["details"]["seconds"]) == {"paper", "ours"}
    assert all(s > 0 for s in pooled["details"]["seconds"].values())
    assert len(notes) == 2 * 3 and sorted(n.split(":")[0] for n in notes) == [
        f"{c} user {u}" for c in ("ours", "paper") for u in (1, 2, 3)
    ]


def test_bad_jobs_and_backend_are_refused(synthetic):
    with pytest.raises(SpottingError, match="evaluate_louo: jobs must be a positive integer"):
        evaluate_louo(synthetic, QUICK, jobs=0)
    with pytest.raises(SpottingError, match="evaluate_louo: backend must be one of"):
        evaluate_louo(synthetic, QUICK, backend="dask")


def test_per_user_standardise_uses_each_users_own_statistics():
    raw = np.array([[1.0, 10.0], [3.0, 10.0], [100.0, 0.0], [300.0, 2.0]])
    z = per_user_standardise(raw, np.array([1, 1, 2, 2]))
    np.testing.assert_allclose(z, [[-1, 0], [1, 0], [-1, -1], [1, 1]])


def test_settings_and_data_are_validated(synthetic):
    with pytest.raises(
        SpottingError, match="LouoSettings.ensemble must be a positive integer, got 0"
    ):
        LouoSettings(ensemble=0)
    with pytest.raises(SpottingError, match="expected 'paper' and/or 'ours', got \\['mine'\\]"):
        LouoSettings(configs=("mine",))
    one = type(synthetic)(
        synthetic.user[:96] * 0 + 1,
        synthetic.gesture[:96],
        synthetic.raw[:96],
        synthetic.angles_deg[:96],
    )
    with pytest.raises(TrainingDataError, match="needs at least 2 users, the data holds 1"):
        evaluate_louo(one, QUICK)


def test_real_uc2017_ours_runs_on_every_user_quickly():
    data = load_uc2017(default_path())
    r = evaluate_louo(data, LouoSettings(ours_epochs=40, ensemble=1, configs=("ours",)))
    louo = r["louo"]
    assert set(louo) == {"ours", "open_set"} and set(louo["ours"]["per_user"]) == {
        str(u) for u in data.users
    }
    assert (
        louo["ours"]["accuracy"] > 60.0
    )  # 40 epochs only: far from the full run, far above chance (4 %)


@pytest.fixture(scope="module")
def real_louo():
    """The full protocol on the shipped UC2017 data (about 11 minutes of CPU), run once for the
    tests below, on 2 worker processes (the figures do not depend on it)."""
    return evaluate_louo(load_uc2017(default_path()), jobs=2)["louo"]


@pytest.mark.slow
def test_real_uc2017_full_protocol_reproduces_the_reported_figures(real_louo):
    """The documented figures: paper 86.9 %, ours 91.9 % 24-way LOUO."""
    r = real_louo
    assert r["paper"]["accuracy"] == pytest.approx(86.9, abs=1.5)
    assert r["ours"]["accuracy"] == pytest.approx(91.9, abs=1.0)
    assert r["open_set"]["ours"]["recognised"] > r["open_set"]["paper"]["recognised"]
    assert r["open_set"]["ours"]["false_accept"] < 3.0


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 12 target: >= 95 % without any labelled sample of the test user; measured 91.9 % "
    "(ours, 24-way LOUO; user 1 lowest, docs/spotting.md)",
)
def test_real_uc2017_without_enrollment_reaches_95_percent(real_louo):
    assert real_louo["ours"]["accuracy"] >= 95.0


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 12 target: open set >= 90 % recognised with <= 1 % of non-gestures accepted; "
    "measured 86.4 % with 1.9 % (ours, the two nets in series at thresholds 0.5)",
)
def test_real_uc2017_open_set_reaches_90_percent_with_1_percent_false_accepts(real_louo):
    o = real_louo["open_set"]["ours"]
    assert o["recognised"] >= 90.0 and o["false_accept"] <= 1.0
