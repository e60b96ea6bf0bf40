"""The trajectory file (teleop.control.trajectory) read and written through glove.io.archive."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleop.control.trajectory import Trajectory, TrajectoryFileError
from teleop.errors import TeleopError
from tests.support.glove_fixtures import assert_damage_is_refused

GOLDEN = sorted((Path(__file__).resolve().parents[2] / "golden").glob("*.npz"))


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_a_golden_file_saved_again_is_byte_identical(path, tmp_path):
    Trajectory.load(path).save(tmp_path / path.name)
    assert (tmp_path / path.name).read_bytes() == path.read_bytes()


def test_damaged_trajectory_files_raise_trajectory_file_error(tmp_path):
    assert issubclass(TrajectoryFileError, TeleopError)
    refused = assert_damage_is_refused(
        GOLDEN[0].read_bytes(), Trajectory.load, TrajectoryFileError, tmp_path, n=400, seed=5
    )
    assert refused > 300


@pytest.mark.parametrize("version", [np.bool_(True), np.float64(1.0)])
def test_a_version_that_only_equals_1_is_refused(tmp_path, version):
    with np.load(GOLDEN[0]) as z:
        arrays = dict(z)
    arrays["version"] = version
    np.savez(tmp_path / "v.npz", **arrays)
    with pytest.raises(
        TrajectoryFileError, match=r"v\.npz: trajectory version .* is not an integer"
    ):
        Trajectory.load(tmp_path / "v.npz")


def test_a_malformed_field_is_named(tmp_path):
    with np.load(GOLDEN[0]) as z:
        arrays = dict(z)
    arrays["q_rad"] = arrays["q_rad"][:, :5]
    np.savez(tmp_path / "q.npz", **arrays)
    with pytest.raises(TrajectoryFileError, match=r"q\.npz: field 'q_rad' missing or not 2-D"):
        Trajectory.load(tmp_path / "q.npz")
