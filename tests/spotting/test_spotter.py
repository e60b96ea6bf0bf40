"""Tests of spotting/spotter.py: the two-net decision logic, online = run, save/load bit-exact,
speed."""

from __future__ import annotations

import numpy as np
import pytest

from glove.sample import GloveSample
from spotting.config import SpotterConfig
from spotting.errors import ModelFileError, SpottingError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.spotter import Spotter
from spotting.training.pipeline import train_spotter
from tests.support import synth as _synth

G = [f"G{i}" for i in range(1, 6)]


@pytest.fixture(scope="module")
def lib():
    return _synth.shapes(5)


@pytest.fixture(scope="module")
def trained(lib):
    cfg = SpotterConfig.ours(epochs=150, random_shapes=400)
    spotter, _ = train_spotter([_synth.demonstrations(G, lib, reps=4)], cfg)
    assert spotter.net2 is not None
    return spotter


def _constant_net(n_out, bias):
    """A net whose outputs are sigmoid(bias) whatever the input (all weights zero)."""
    net = MLP(n_out, None)
    net.b2[:] = bias
    return net


def _sample(i, value=0.0):
    return GloveSample(i * 0.015, np.full(22, value))


def test_net1_accepts_its_highest_output_above_the_threshold_after_warm_up():
    cfg = SpotterConfig(n_lag=2, accept_threshold=0.8)
    sp = Spotter(
        _constant_net(2, [2.0, -2.0]), ["A", "B"], Scaler.identity(), cfg
    )  # y = 0.88, 0.12
    spots = [sp.push(_sample(i)) for i in range(4)]
    assert [s.gesture for s in spots] == [None, None, "A", "A"]
    assert [s.rejected_by for s in spots[:2]] == ["net1", "net1"]
    assert np.all(spots[0].net1 == 0) and spots[0].candidate is None
    assert [s.fresh for s in spots] == [False, False, True, False]
    assert spots[2].candidate == "A" and spots[2].net2 is None and spots[2].rejected_by is None
    np.testing.assert_allclose(spots[2].net1, 1 / (1 + np.exp(-np.array([2.0, -2.0]))))
    low = Spotter(_constant_net(2, [1.0, -2.0]), ["A", "B"], Scaler.identity(), cfg)  # 0.73 < 0.8
    s = [low.push(_sample(i)) for i in range(3)][-1]
    assert s.gesture is None and s.candidate is None and s.rejected_by == "net1"


def test_net2_has_priority_over_an_accepted_gesture():
    cfg = SpotterConfig(n_lag=0, reject_threshold=0.9)
    veto = Spotter(
        _constant_net(1, [3.0]),
        ["A"],
        Scaler.identity(),
        cfg,
        _constant_net(2, [3.0, 0.0]),
        ["N1", "N2"],
    )
    s = veto.push(_sample(0))
    assert (s.gesture, s.candidate, s.rejected_by) == (None, "A", "net2")
    assert s.net2 is not None and s.net2.shape == (2,) and s.net2[0] > 0.9
    weak = Spotter(
        _constant_net(1, [3.0]),
        ["A"],
        Scaler.identity(),
        cfg,
        _constant_net(2, [2.0, 0.0]),
        ["N1", "N2"],
    )
    assert weak.push(_sample(0)).gesture == "A"  # 0.88 < 0.9: no veto


def test_filter_holds_back_a_new_gesture_for_k_samples():
    cfg = SpotterConfig(n_lag=0, min_active_k=3, release_m=2)
    sp = Spotter(_constant_net(1, [3.0]), ["A"], Scaler.identity(), cfg)
    spots = [sp.push(_sample(i)) for i in range(4)]
    assert [s.gesture for s in spots] == [None, None, "A", "A"]
    assert [s.rejected_by for s in spots] == ["filter", "filter", None, None]
    assert [s.fresh for s in spots] == [False, False, True, False]
    sp.reset()
    assert sp.push(_sample(0)).gesture is None


def test_run_gives_exactly_the_online_decisions(trained, lib):
    rec = _synth.stream(G * 2, lib, seed=11)
    spots = trained.run(rec)
    trained.reset()
    online = [trained.push(s) for s in rec.samples()]
    assert online == trained.run_online(rec)
    assert len(spots) == len(rec) == len(online)
    # the batch path: identical decisions; net outputs to rounding (matrix-matrix products)
    for a, b in zip(spots, online, strict=True):
        assert (a.t, a.gesture, a.fresh, a.candidate, a.rejected_by) == (
            b.t,
            b.gesture,
            b.fresh,
            b.candidate,
            b.rejected_by,
        )
        np.testing.assert_allclose(a.net1, b.net1, rtol=0, atol=1e-12)
        assert (a.net2 is None) == (b.net2 is None)
    assert any(s.rejected_by == "net2" for s in spots) or any(s.net2 is not None for s in spots)


def test_save_load_round_trips_outputs_and_decisions_bit_for_bit(trained, lib, tmp_path):
    path = trained.save(tmp_path / "model")
    assert path.name == "model.npz" and not list(tmp_path.glob(".*tmp"))
    back = Spotter.load(path)
    assert back.gesture_classes == trained.gesture_classes
    assert back.nongesture_classes == trained.nongesture_classes and back.config == trained.config
    np.testing.assert_array_equal(back.net1.params, trained.net1.params)
    np.testing.assert_array_equal(back.scaler.gain, trained.scaler.gain)
    rec = _synth.stream(G[::-1] * 2, lib, seed=12)
    a, b = trained.run(rec), back.run(rec)
    assert a == b  # Spot equality compares net outputs with array_equal: bit-exact
    assert [s.gesture for s in a] == [s.gesture for s in b]
    assert back.meta["training"]["gesture_classes"] == list(G)


def test_load_errors_name_the_file(tmp_path, trained):
    with pytest.raises(ModelFileError, match="nope.npz: no such model file"):
        Spotter.load(tmp_path / "nope.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ModelFileError, match="junk.npz: not a readable .npz model"):
        Spotter.load(junk)
    pick = tmp_path / "pickled.npz"
    np.savez(pick, header=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ModelFileError, match="pickled.npz: holds a pickled \\(object\\) payload"):
        Spotter.load(pick)
    path = trained.save(tmp_path / "m.npz")
    with np.load(path) as z:
        arrays = dict(z)
    import json

    h = json.loads(arrays["header"].tobytes())
    h["version"] = 99
    arrays["header"] = np.frombuffer(json.dumps(h).encode(), np.uint8)
    np.savez(tmp_path / "v99.npz", **arrays)
    with pytest.raises(
        ModelFileError, match="v99.npz: unknown model version 99; this build reads version 1"
    ):
        Spotter.load(tmp_path / "v99.npz")
    h["version"] = 1
    h["format"] = "other"
    arrays["header"] = np.frombuffer(json.dumps(h).encode(), np.uint8)
    np.savez(tmp_path / "fmt.npz", **arrays)
    with pytest.raises(
        ModelFileError, match="header format is 'other', expected 'glove-teleop-spotter'"
    ):
        Spotter.load(tmp_path / "fmt.npz")
    h["format"] = "glove-teleop-spotter"
    arrays["header"] = np.frombuffer(json.dumps(h).encode(), np.uint8)
    del arrays["net1_W2"]
    np.savez(tmp_path / "short.npz", **arrays)
    with pytest.raises(ModelFileError, match="short.npz: missing array 'net1_W2'"):
        Spotter.load(tmp_path / "short.npz")
    with pytest.raises(ModelFileError, match="folder .* does not exist"):
        trained.save(tmp_path / "no" / "m.npz")


def test_constructor_checks_classes_against_nets():
    with pytest.raises(SpottingError, match="net 1 has 2 outputs but 3 gesture classes"):
        Spotter(MLP(2, None), ["A", "B", "C"], Scaler.identity(), SpotterConfig())
    with pytest.raises(SpottingError, match="class names must be unique across both nets"):
        Spotter(MLP(1, None), ["A"], Scaler.identity(), SpotterConfig(), MLP(1, None), ["A"])


def test_run_with_progress_gives_the_same_spots_and_reports_the_end(trained, lib):
    rec = _synth.stream(G, lib, seed=14)
    calls = []
    assert trained.run(rec, progress=lambda done, n: calls.append((done, n))) == trained.run(rec)
    assert calls[-1] == (len(rec), len(rec))
