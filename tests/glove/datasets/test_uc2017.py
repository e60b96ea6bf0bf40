"""UC2017 import: the real CSV, per-user calibration, zero clipping, errors naming
file/line/column."""

from __future__ import annotations

import numpy as np
import pytest

from glove.calibration import Calibration
from glove.datasets.uc2017 import (
    GESTURE_CLASSES,
    HEADER,
    NON_GESTURE_CLASSES,
    default_path,
    fit_user_calibration,
    load_uc2017,
    to_recording,
)
from glove.errors import DatasetError
from glove.io.recording import Phase, load_recording
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG

REAL = default_path()


CSV_HEADER = ",".join(HEADER)


def _write(tmp_path, rows, header=CSV_HEADER):
    p = tmp_path / "uc.csv"
    p.write_text(header + "\n" + "".join(",".join(str(v) for v in r) + "\n" for r in rows))
    return p


def _row(user=1, gesture=1, raw=None):
    raw = list(range(10, 10 + N_SENSORS)) if raw is None else raw
    return [user, gesture, *raw]


def test_real_file_has_the_documented_shape_and_counts():
    d = load_uc2017(REAL)
    assert len(d) == 2160
    assert d.users == (1, 2, 3, 4, 5, 6)
    assert [int(np.sum(d.user == u)) for u in d.users] == [600, 600, 360, 240, 240, 120]
    assert np.array_equal(np.unique(d.gesture), np.arange(1, 25))
    assert d.raw.dtype == np.uint8 and d.raw.shape == (2160, N_SENSORS)
    assert d.user.dtype == np.int32 and d.gesture.dtype == np.int16
    assert d.angles_deg.dtype == np.float64 and np.all(np.isfinite(d.angles_deg))
    assert set(d.calibrations) == set(d.users)


def test_real_file_zeros_are_clipped_to_one():
    d = load_uc2017(REAL)
    # row 1 (line 2) has s17 == 0 in the CSV
    assert d.raw[0, 16] == 1
    assert d.raw.min() >= 1
    assert d.zeros_clipped == 62


def test_angles_are_each_users_calibration_of_the_raw_bytes():
    d = load_uc2017(REAL)
    for u, cal in d.calibrations.items():
        rows = d.user == u
        assert np.array_equal(d.angles_deg[rows], cal.to_degrees(d.raw[rows]))
        assert cal.user == f"uc2017-user-{u}"


def test_per_user_robust_range_maps_onto_the_layout_range():
    d = load_uc2017(REAL)
    narrow_seen = 0
    for u in d.users:
        a = d.angles_deg[d.user == u]
        r = d.raw[d.user == u].astype(float)
        wide = np.percentile(r, 98, axis=0) - np.percentile(r, 2, axis=0) >= 8
        narrow_seen += int(np.sum(~wide))
        lo, hi = np.percentile(a, 2, axis=0), np.percentile(a, 98, axis=0)
        np.testing.assert_allclose(lo[wide], RANGE_LO_DEG[wide], atol=1e-9)
        np.testing.assert_allclose(hi[wide], RANGE_HI_DEG[wide], atol=1e-9)
        default_gain = Calibration.default().gain_deg_per_count
        assert np.array_equal(d.calibrations[u].gain_deg_per_count[~wide], default_gain[~wide])
    # little DIP (channel 17) barely moves for users 3, 4 and 5 in this file
    assert narrow_seen == 3


def test_open_set_split_is_1_to_18_and_19_to_24():
    assert list(GESTURE_CLASSES) == list(range(1, 19))
    assert list(NON_GESTURE_CLASSES) == list(range(19, 25))


def test_to_recording_labels_users_phases_and_round_trips(tmp_path):
    d = load_uc2017(REAL)
    r = to_recording(d)
    assert len(r) == len(d)
    assert r.class_names == tuple(str(i) for i in range(1, 25))
    assert [r.label_of(i) for i in range(3)] == [str(g) for g in d.gesture[:3]]
    assert np.all(r.phase == Phase.HOLD)
    assert np.array_equal(r.user, d.user)
    assert np.array_equal(r.raw, d.raw)
    np.testing.assert_allclose(np.diff(r.t), 0.015)
    assert r.meta["kind"] == "snapshots"
    assert Calibration.from_dict(r.meta["calibrations"]["3"]) == d.calibrations[3]
    back = load_recording(r.save(tmp_path / "uc.npz"))
    assert np.array_equal(back.angles, r.angles) and np.array_equal(back.label, r.label)


def test_single_user_recording_carries_that_users_calibration(tmp_path):
    rng = np.random.default_rng(0)
    rows = [_row(7, 1 + i % 24, rng.integers(1, 256, N_SENSORS).tolist()) for i in range(40)]
    d = load_uc2017(_write(tmp_path, rows))
    assert to_recording(d).calibration == d.calibrations[7]


def test_near_constant_channel_keeps_the_default_gain():
    raw = np.tile(np.arange(1, N_SENSORS + 1) * 10, (50, 1)).astype(float)
    raw[:, 0] = 100.0  # constant channel 0
    raw[:, 1] = np.linspace(20, 220, 50)
    cal = fit_user_calibration(raw, 1)
    assert cal.gain_deg_per_count[0] == Calibration.default().gain_deg_per_count[0]
    assert cal.to_degrees(raw[:1])[0, 0] == pytest.approx(0.5 * (RANGE_LO_DEG[0] + RANGE_HI_DEG[0]))
    assert np.all(np.isfinite(cal.gain_deg_per_count))


def test_missing_file_names_the_path_and_the_env_variable(tmp_path):
    with pytest.raises(
        DatasetError, match=r"nope\.csv: no such UC2017 file \(set \$GLOVE_TELEOP_UC2017"
    ):
        load_uc2017(tmp_path / "nope.csv")


def test_bad_header_names_line_1_and_the_column(tmp_path):
    p = _write(tmp_path, [_row()], header=",".join(HEADER).replace("s05", "x05"))
    with pytest.raises(
        DatasetError, match=r"uc\.csv, line 1, column 7: header expected 's05', got 'x05'"
    ):
        load_uc2017(p)


def test_non_integer_cell_names_line_and_column(tmp_path):
    rows = [_row(), _row()]
    rows[1][5] = "abc"
    with pytest.raises(
        DatasetError,
        match=r"uc\.csv, line 3, column 6 \(s04\): expected an integer 0–255, got 'abc'",
    ):
        load_uc2017(_write(tmp_path, rows))


def test_out_of_range_byte_and_class_are_refused(tmp_path):
    rows = [_row()]
    rows[0][23] = 256
    with pytest.raises(
        DatasetError, match=r"line 2, column 24 \(s22\): expected an integer 0–255, got 256"
    ):
        load_uc2017(_write(tmp_path, rows))
    with pytest.raises(
        DatasetError, match=r"line 2, column 2 \(gesture\): expected an integer 1–24, got 25"
    ):
        load_uc2017(_write(tmp_path, [_row(gesture=25)]))


def test_short_row_names_the_line(tmp_path):
    rows = [_row(), _row()[:-1]]
    with pytest.raises(DatasetError, match=r"line 3: expected 24 columns, got 23"):
        load_uc2017(_write(tmp_path, rows))


def test_empty_file_and_header_only_are_refused(tmp_path):
    p = tmp_path / "e.csv"
    p.write_text("")
    with pytest.raises(DatasetError, match="empty file; expected the header line user,gesture,s01"):
        load_uc2017(p)
    with pytest.raises(DatasetError, match="no data rows after the header"):
        load_uc2017(_write(tmp_path, []))


def test_env_variable_overrides_default_path(tmp_path, monkeypatch):
    p = _write(tmp_path, [_row()])
    monkeypatch.setenv("GLOVE_TELEOP_UC2017", str(p))
    assert default_path() == p
    assert len(load_uc2017()) == 1
