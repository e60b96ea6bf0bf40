"""spotting.model_file: the spotter's model file, read and written through glove.io.archive."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from spotting.config import SpotterConfig
from spotting.errors import ModelFileError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.spotter import Spotter
from tests.support.glove_fixtures import assert_damage_is_refused, simple_recording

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
    assert new.save(tmp_path / "again.npz").read_bytes() == OLD_MODEL.read_bytes()


def test_damaged_model_files_raise_model_file_error(tmp_path):
    refused = assert_damage_is_refused(
        OLD_MODEL.read_bytes(), Spotter.load, ModelFileError, tmp_path, n=400, seed=11
    )
    assert refused > 300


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
