"""spotting.model_file: the spotter's model file, read and written through glove.io.archive."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spotting.config import SpotterConfig
from spotting.errors import ModelFileError, SpottingError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.spotter import Spotter
from tests.support.glove_fixtures import (
    assert_damage_is_refused,
    assert_same_file_but_its_digest,
    simple_recording,
)
from tests.support.hostile_json import HOSTILE_JSON

OLD_MODEL = Path(__file__).parent / "data" / "model_v1.npz"


def _spotter() -> Spotter:
    """The spotter that tests/spotting/data/model_v1.npz holds (written before model_file)."""
    rng = np.random.default_rng(8)
    return Spotter(
        MLP(3, rng, n_in=44, n_hidden=4),
        ["G1", "G2", "G3"],
        Scaler.identity(),
        SpotterConfig(),
        MLP(2, rng, n_in=44, n_hidden=4),
        ["N1", "N2"],
        meta={"written_by": "spotter.py before model_file.py"},
    )


def test_a_model_written_before_model_file_loads_and_decides_as_before(tmp_path):
    old, new = Spotter.load(OLD_MODEL), _spotter()
    assert old.gesture_classes == new.gesture_classes and old.meta == new.meta
    rec = simple_recording(40, seed=3)
    assert old.run(rec) == new.run(rec)
    assert_same_file_but_its_digest(new.save(tmp_path / "again.npz"), OLD_MODEL)


def test_damaged_model_files_raise_model_file_error(tmp_path):
    refused = assert_damage_is_refused(
        OLD_MODEL.read_bytes(), Spotter.load, ModelFileError, tmp_path, n=400, seed=11
    )
    assert refused > 300


@pytest.mark.slow
def test_two_thousand_damaged_model_files_raise_model_file_error(tmp_path):
    # the fault campaign: no traceback in 2 000 mutants (truncations, flips, re-zipped members)
    refused = assert_damage_is_refused(
        OLD_MODEL.read_bytes(), Spotter.load, ModelFileError, tmp_path, n=2000, seed=2026
    )
    assert refused > 1500


@pytest.mark.parametrize("version", [True, 1.0])
def test_a_version_that_only_equals_1_is_refused(tmp_path, version):
    with np.load(OLD_MODEL) as z:
        arrays = dict(z)
    h = json.loads(arrays["header"].tobytes())
    h["version"] = version
    arrays["header"] = np.frombuffer(json.dumps(h).encode(), np.uint8)
    np.savez(tmp_path / "v.npz", **arrays)
    with pytest.raises(ModelFileError, match=r"v\.npz: model version .* is not an integer"):
        Spotter.load(tmp_path / "v.npz")


def test_net_2_arrays_are_required_when_the_header_names_non_gestures(tmp_path):
    with np.load(OLD_MODEL) as z:
        arrays = {k: v for k, v in z.items() if k != "net2_b2"}
    np.savez(tmp_path / "n.npz", **arrays)
    with pytest.raises(ModelFileError, match=r"n\.npz: missing array 'net2_b2'"):
        Spotter.load(tmp_path / "n.npz")


def _rewrite(tmp_path, name="m.npz", header=None, **members) -> Path:
    """tests/spotting/data/model_v1.npz with some members (or header fields) replaced."""
    with np.load(OLD_MODEL) as z:
        arrays = dict(z)
    arrays.update(members)
    if header:
        h = json.loads(arrays["header"].tobytes())
        for k, v in header.items():
            h["config"][k] = v
        arrays["header"] = np.frombuffer(json.dumps(h).encode(), np.uint8)
    np.savez(tmp_path / name, **arrays)
    return tmp_path / name


def _member(name: str) -> np.ndarray:
    with np.load(OLD_MODEL) as z:
        return np.array(z[name])


@pytest.mark.parametrize(
    ("member", "index", "value", "shown"),
    [
        ("net1_W2", (1, 2), np.inf, "inf"),
        ("net2_b2", (0,), np.nan, "nan"),
        ("net1_W1", (5, 0), -np.inf, "-inf"),
        ("scaler_offset", (3,), np.nan, "nan"),
    ],
)
def test_a_non_finite_weight_or_scaler_is_refused_naming_the_member(
    tmp_path, member, index, value, shown
):
    # one inf in net1_W2 turned a G2->G1 session into RX+; NaN in net 2 disabled the veto
    a = _member(member)
    a[index] = value
    path = _rewrite(tmp_path, **{member: a})
    with pytest.raises(ModelFileError) as info:
        Spotter.load(path)
    at = ", ".join(map(str, index))
    assert str(info.value) == f"{path}: {member}[{at}] is {shown}, expected a finite number"


def test_a_zero_scaler_gain_is_refused(tmp_path):
    gain = _member("scaler_gain")
    gain[7] = 0.0
    path = _rewrite(tmp_path, scaler_gain=gain)
    with pytest.raises(ModelFileError) as info:
        Spotter.load(path)
    assert str(info.value) == f"{path}: scaler_gain[7] is 0, expected a nonzero gain"


@pytest.mark.parametrize("n_lag", [1001, 10**9])
def test_an_absurd_n_lag_is_refused_before_any_allocation(tmp_path, n_lag):
    path = _rewrite(tmp_path, header={"n_lag": n_lag})
    with pytest.raises(ModelFileError) as info:
        Spotter.load(path)
    assert str(info.value) == (
        f"{path}: header config n_lag is {n_lag}, expected 0 to 1000 samples"
    )


def test_a_text_member_is_refused(tmp_path):
    path = _rewrite(tmp_path, net1_b1=np.array(["a", "b", "c", "d"]))
    with pytest.raises(ModelFileError, match=r"m\.npz: net1_b1 has dtype <U1, expected float64"):
        Spotter.load(path)


def test_the_constructor_refuses_non_finite_weights_zero_gains_and_absurd_lags():
    net = MLP(2, np.random.default_rng(0), n_in=44, n_hidden=3)
    net.W2[0, 0] = np.inf
    with pytest.raises(SpottingError, match="net 1 has a non-finite weight"):
        Spotter(net, ["A", "B"], Scaler.identity(), SpotterConfig())
    good = MLP(2, np.random.default_rng(0), n_in=44, n_hidden=3)
    zero = Scaler(offset=np.zeros(44), gain=np.r_[np.zeros(1), np.ones(43)])
    with pytest.raises(SpottingError, match="scaler gain is 0"):
        Spotter(good, ["A", "B"], zero, SpotterConfig())
    with pytest.raises(SpottingError, match="n_lag is 5000, expected 0 to 1000"):
        Spotter(good, ["A", "B"], Scaler.identity(), SpotterConfig(n_lag=5000))


def _rewrite_header(tmp_path, edit) -> Path:
    """tests/spotting/data/model_v1.npz with its JSON header edited by ``edit(header)``."""
    with np.load(OLD_MODEL) as z:
        arrays = dict(z)
    h = json.loads(arrays["header"].tobytes())
    edit(h)
    # "BIG" stands for a number json.dumps cannot write (4 400 digits)
    text = json.dumps(h).replace('"BIG"', "9" * 4400).replace('"HUGE"', "1" + "0" * 400)
    arrays["header"] = np.frombuffer(text.encode(), np.uint8)
    np.savez(tmp_path / "m.npz", **arrays)
    return tmp_path / "m.npz"


def test_a_config_that_lost_a_field_is_refused_not_defaulted(tmp_path):
    # min_active_k 8 silently became 1 when the field was lost
    path = _rewrite_header(tmp_path, lambda h: h["config"].pop("min_active_k"))
    with pytest.raises(ModelFileError) as info:
        Spotter.load(path)
    assert str(info.value) == (
        f"{path}: header config: missing SpotterConfig field(s) min_active_k; a model file "
        f"names every field (a damaged header?)"
    )


def test_empty_nongesture_classes_beside_net_2_is_refused(tmp_path):
    path = _rewrite_header(tmp_path, lambda h: h.update(nongesture_classes=[]))
    with pytest.raises(ModelFileError, match=r"m\.npz: holds net 2 but header nongesture_classes"):
        Spotter.load(path)


@pytest.mark.parametrize(
    ("edit", "msg"),
    [
        (lambda h: h.update(gesture_classes=[]), "gesture_classes is empty"),
        (lambda h: h.update(gesture_classes=5), "gesture_classes is 5, expected a list"),
        (lambda h: h.pop("nongesture_classes"), "missing field 'nongesture_classes'"),
        (lambda h: h.update(gesture_classes=["G1", "\ud800", "G3"]), "lone surrogate"),
        (lambda h: h.update(meta=[1]), "meta is a JSON list, expected a JSON object"),
        (lambda h: h["config"].update(n_lag="BIG"), "header is not UTF-8 JSON"),
        (lambda h: h["config"].update(alpha="HUGE"), "header is not UTF-8 JSON"),
    ],
)
def test_a_damaged_header_field_is_one_error_naming_the_file(tmp_path, edit, msg):
    path = _rewrite_header(tmp_path, edit)
    with pytest.raises(ModelFileError, match=str(path).replace(".", r"\.") + ": .*" + msg):
        Spotter.load(path)


@pytest.mark.parametrize(
    ("member", "value", "bound"),
    [("net1_W1", 1e308, "10000"), ("net2_b1", -2e4, "10000"), ("scaler_gain", 1e7, "1e+06")],
)
def test_a_finite_weight_beyond_what_training_produces_is_refused(tmp_path, member, value, bound):
    a = _member(member)
    a.reshape(-1)[0] = value
    path = _rewrite(tmp_path, **{member: a})
    with pytest.raises(ModelFileError) as info:
        Spotter.load(path)
    at = ", ".join("0" * a.ndim)
    assert str(info.value) == (
        f"{path}: {member}[{at}] is {value!r}, expected at most {bound} in magnitude "
        f"(more than training can produce)"
    )


def test_a_spotter_with_an_unloadable_weight_is_never_written(tmp_path):
    s = _spotter()
    s.net1.W1[0, 0] = 1e5
    with pytest.raises(ModelFileError, match="net1_W1"):
        s.save(tmp_path / "big.npz")
    assert not (tmp_path / "big.npz").exists()


_HOSTILE = [*HOSTILE_JSON, '"BIG"', '"HUGE"', '["G1", "G1"]', '["G1", ""]']


@settings(max_examples=80, deadline=None)
@given(
    field=st.sampled_from(
        [
            "gesture_classes",
            "nongesture_classes",
            "meta",
            "config",
            "config.n_lag",
            "config.hidden",
            "config.min_active_k",
            "config.alpha",
            "config.trainer",
            "config.nongestures",
            "config.seed",
        ]
    ),
    value=st.sampled_from(_HOSTILE),
)
def test_fuzzed_model_header_loads_or_is_one_model_file_error(tmp_path_factory, field, value):
    tmp = tmp_path_factory.mktemp("fuzz")

    def edit(h):
        *outer, last = field.split(".")
        (h[outer[0]] if outer else h)[last] = "@@V@@"

    path = _rewrite_header(tmp, edit)
    with np.load(path) as z:
        arrays = dict(z)
    text = arrays["header"].tobytes().decode().replace('"@@V@@"', value)
    text = text.replace('"BIG"', "9" * 4400).replace('"HUGE"', "1" + "0" * 400)
    arrays["header"] = np.frombuffer(text.encode(), np.uint8)
    np.savez(path, **arrays)
    try:
        Spotter.load(path)
    except ModelFileError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)
