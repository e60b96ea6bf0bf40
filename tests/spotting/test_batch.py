"""Tests of spotting/batch.py and spotting/spot_arrays.py: the batch path decides as push."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glove.io.recording import Recording
from spotting.batch import CHUNK, min_active_runs
from spotting.config import SpotterConfig
from spotting.features import Scaler
from spotting.min_active import MinActiveFilter
from spotting.mlp import MLP
from spotting.spot_arrays import NONE, SpotArrays
from spotting.spotter import Spotter


def _recording(angles: np.ndarray) -> Recording:
    n = len(angles)
    return Recording(t=np.arange(n) * 0.015, angles=angles, button=np.zeros(n, bool), source="test")


def _spotter(
    seed: int,
    k1: int,
    k2: int,
    n_lag: int,
    acc: float,
    rej: float,
    k: int,
    m: int,
    still: tuple[int, float] = (0, 0.0),
):
    rng = np.random.default_rng(seed)
    net1 = MLP(k1, rng, n_hidden=int(rng.integers(2, 12)))
    # outputs that depend on the input and spread over both sides of the thresholds
    net1.W2 *= 8.0
    net1.b2[:] = rng.normal(0.0, 1.0, k1)
    if seed % 5 == 0:  # exact ties between outputs: argmax must pick the same (first) class
        net1.W2[:, 1:] = net1.W2[:, :1]
        net1.b2[:] = net1.b2[0]
    net2 = None
    names2: list[str] = []
    if k2:
        net2 = MLP(k2, rng, n_hidden=int(rng.integers(2, 12)))
        net2.W2 *= 8.0
        net2.b2[:] = rng.normal(-1.0, 1.0, k2)
        names2 = [f"N{i}" for i in range(k2)]
    cfg = SpotterConfig(
        n_lag=n_lag,
        accept_threshold=acc,
        reject_threshold=rej,
        min_active_k=k,
        release_m=m,
        stillness_window=still[0],
        stillness_deg_s=still[1],
    )
    scaler = Scaler(offset=rng.normal(0, 10, 44), gain=rng.uniform(0.01, 0.2, 44))
    return Spotter(net1, [f"G{i}" for i in range(k1)], scaler, cfg, net2, names2)


def _assert_same_as_push(sp: Spotter, rec: Recording) -> SpotArrays:
    got = sp.run(rec)
    online = sp.run_online(rec)
    assert len(got) == len(online) == len(rec)
    assert [s.gesture for s in online] == got.gestures()
    for a, b in zip(got, online, strict=True):
        assert (a.t, a.gesture, a.fresh, a.candidate, a.rejected_by) == (
            b.t,
            b.gesture,
            b.fresh,
            b.candidate,
            b.rejected_by,
        )
        np.testing.assert_allclose(a.net1, b.net1, rtol=0, atol=1e-12)
        assert (a.net2 is None) == (b.net2 is None)
        if a.net2 is not None:
            np.testing.assert_allclose(a.net2, b.net2, rtol=0, atol=1e-12)
    return got


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(0, 400),
    k1=st.integers(1, 6),
    k2=st.integers(0, 4),
    n_lag=st.integers(0, 8),
    acc=st.sampled_from([0.0, 0.3, 0.5, 0.7, 0.9, 1.0]),
    rej=st.sampled_from([0.0, 0.5, 0.8, 1.0]),
    k=st.integers(1, 12),
    m=st.integers(1, 12),
    levels=st.integers(1, 6),
    still=st.sampled_from([(0, 0.0), (1, 200.0), (3, 50.0), (3, 2000.0), (6, 400.0)]),
)
def test_batch_run_decides_exactly_as_push(seed, n, k1, k2, n_lag, acc, rej, k, m, levels, still):
    rng = np.random.default_rng(seed)
    # few distinct angle levels held for random stretches: runs of equal decisions, like holds
    held = rng.integers(0, levels, max(1, n // 7 + 1)).repeat(7)[:n]
    angles = rng.normal(0, 40, (levels, 22))[held] + rng.normal(0, 2, (n, 22)) * (seed % 3 == 0)
    sp = _spotter(seed, k1, k2, n_lag, acc, rej, k, m, still)  # still: the stillness gate
    _assert_same_as_push(sp, _recording(angles))


def test_batch_run_crosses_chunks_and_reports_progress_to_the_end():
    rng = np.random.default_rng(1)
    n = 2 * CHUNK + 123
    angles = rng.normal(0, 40, (6, 22))[rng.integers(0, 6, n // 20 + 1).repeat(20)[:n]]
    sp = _spotter(3, 4, 3, 5, 0.6, 0.7, 4, 3)
    calls: list[tuple[int, int]] = []
    got = sp.run(_recording(angles), progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (n, n) and [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert got == _assert_same_as_push(sp, _recording(angles))
    assert len(set(got.gestures())) > 2  # the stream exercises several gestures


@settings(max_examples=200, deadline=None)
@given(
    decisions=st.lists(st.sampled_from([None, "A", "B", "C"]), max_size=200),
    k=st.integers(1, 10),
    m=st.integers(1, 10),
)
def test_min_active_runs_equals_the_online_filter(decisions, k, m):
    codes = np.array([NONE if d is None else "ABC".index(d) for d in decisions], dtype=np.int64)
    want = MinActiveFilter(k, m).run(decisions)
    got = min_active_runs(codes, k, m)
    assert [None if c == NONE else "ABC"[c] for c in got.tolist()] == want


def test_spot_arrays_without_outputs_keep_the_decisions_and_are_small():
    rng = np.random.default_rng(4)
    angles = rng.normal(0, 40, (4, 22))[rng.integers(0, 4, 300).repeat(10)]
    sp = _spotter(7, 5, 2, 3, 0.5, 0.8, 3, 2)
    full, lean = sp.run(_recording(angles)), sp.run(_recording(angles), outputs=False)
    assert lean.same_decisions(full) and lean.net1 is None and lean.net2 is None
    assert lean != full  # equality also compares the kept outputs
    per_sample = sum(
        a.nbytes
        for a in (lean.t, lean.gesture, lean.fresh, lean.candidate, lean.rejected, lean.net2_used)
    ) / len(lean)
    assert per_sample <= 16
    assert lean[0].net1.size == 0 and lean[-1].t == full[-1].t
    with pytest.raises(IndexError, match="sample 3000 out of range"):
        lean.spot(3000)
