"""Calibration: raw byte ⇄ degrees, the default, JSON files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from glove.calibration import RAW_MAX, RAW_MIN, Calibration
from glove.errors import CalibrationError
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG

gains = hnp.arrays(np.float64, N_SENSORS, elements=st.floats(0.05, 5.0) | st.floats(-5.0, -0.05))
offsets = hnp.arrays(np.float64, N_SENSORS, elements=st.floats(-200, 200))
raws = hnp.arrays(np.uint8, (5, N_SENSORS), elements=st.integers(RAW_MIN, RAW_MAX))


def test_default_maps_1_and_255_to_the_layout_range():
    cal = Calibration.default()
    np.testing.assert_allclose(cal.to_degrees(np.full(N_SENSORS, 1)), RANGE_LO_DEG, atol=1e-12)
    np.testing.assert_allclose(cal.to_degrees(np.full(N_SENSORS, 255)), RANGE_HI_DEG, atol=1e-12)
    assert cal.user == "default"


@settings(max_examples=100, deadline=None)
@given(gains, offsets, raws)
def test_raw_to_degrees_and_back_is_the_identity(gain, offset, raw):
    cal = Calibration(gain, offset, "u")
    assert np.array_equal(cal.to_raw(cal.to_degrees(raw)), raw)


def test_to_raw_clips_to_1_255():
    cal = Calibration.default()
    raw = cal.to_raw(np.stack([RANGE_LO_DEG - 50, RANGE_HI_DEG + 50]))
    assert raw.dtype == np.uint8 and raw[0].tolist() == [1] * 22 and raw[1].tolist() == [255] * 22


@settings(max_examples=50, deadline=None)
@given(gains, offsets, st.text(max_size=10))
def test_json_round_trip_is_exact(tmp_path_factory, gain, offset, user):
    path = tmp_path_factory.mktemp("cal") / "c.json"
    cal = Calibration(gain, offset, user)
    cal.save(path)
    assert Calibration.load(path) == cal
    assert [p.name for p in path.parent.iterdir()] == ["c.json"]


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        (
            {"gain_deg_per_count": np.zeros(N_SENSORS)},
            r"gain_deg_per_count\[0\] is 0; expected a non-zero gain",
        ),
        (
            {"gain_deg_per_count": np.ones(21)},
            r"gain_deg_per_count: expected 22 values, got shape \(21,\)",
        ),
        (
            {"offset_deg": np.r_[np.zeros(21), np.nan]},
            r"offset_deg\[21\] is nan; values must be finite",
        ),
        ({"offset_deg": ["a"] * N_SENSORS}, r"offset_deg: expected 22 numbers"),
    ],
)
def test_invalid_calibrations_name_the_field(kw, msg):
    args = {"gain_deg_per_count": np.ones(N_SENSORS), "offset_deg": np.zeros(N_SENSORS), **kw}
    with pytest.raises(CalibrationError, match=msg):
        Calibration(**args)


def test_wrong_last_axis_is_refused():
    with pytest.raises(
        CalibrationError, match=r"expected raw values with last axis 22, got shape \(3, 5\)"
    ):
        Calibration.default().to_degrees(np.zeros((3, 5)))
    with pytest.raises(CalibrationError, match=r"expected angles with last axis 22"):
        Calibration.default().to_raw(np.zeros(4))


def test_bad_files(tmp_path):
    with pytest.raises(CalibrationError, match=r"nope\.json: no such calibration file"):
        Calibration.load(tmp_path / "nope.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(CalibrationError, match=r"bad\.json: not a JSON calibration file"):
        Calibration.load(tmp_path / "bad.json")
    (tmp_path / "list.json").write_text("[1, 2]")
    with pytest.raises(CalibrationError, match=r"list\.json: expected a JSON object, got list"):
        Calibration.load(tmp_path / "list.json")
    (tmp_path / "half.json").write_text(json.dumps({"gain_deg_per_count": [1] * 22}))
    with pytest.raises(CalibrationError, match=r"half\.json: missing field\(s\) offset_deg"):
        Calibration.load(tmp_path / "half.json")
    with pytest.raises(CalibrationError, match=r"folder .*missing does not exist"):
        Calibration.default().save(tmp_path / "missing" / "c.json")


def test_a_calibration_file_nested_too_deeply_is_one_error(tmp_path):
    p = tmp_path / "deep.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(CalibrationError) as info:
        Calibration.load(p)
    assert str(info.value) == f"{p}: not a JSON calibration file (nested too deeply)"


def test_a_saved_calibration_carries_its_digest_and_an_edited_value_is_refused(tmp_path):
    import json

    p = tmp_path / "c.json"
    cal = Calibration.default()
    cal.save(p)
    d = json.loads(p.read_text())
    assert len(d["sha256"]) == 64 and Calibration.load(p) == cal
    d["offset_deg"][3] += 1.0  # valid JSON, a valid calibration: only the digest tells
    p.write_text(json.dumps(d))
    with pytest.raises(CalibrationError) as info:
        Calibration.load(p)
    assert str(info.value).startswith(f"{p}: content does not match its SHA-256 digest")


def test_a_calibration_written_before_digests_loads_with_a_warning(tmp_path, caplog):
    import json

    p = tmp_path / "old.json"
    p.write_text(json.dumps(Calibration.default().to_dict()))
    with caplog.at_level("WARNING", logger="glove.calibration"):
        assert Calibration.load(p) == Calibration.default()
    assert f"{p}: no content digest (written before digests); loaded unchecked" in caplog.text


def test_byte_flipped_calibration_files_load_or_are_one_calibration_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    good = tmp_path / "good.json"
    Calibration.default().save(good)
    refused = assert_flips_are_refused(
        good.read_bytes(), Calibration.load, CalibrationError, tmp_path / "c.json", n=300, seed=4
    )
    assert refused == 300  # the digest catches every flip that still parses


@pytest.mark.parametrize(
    ("field", "value", "bound"),
    [
        ("gain_deg_per_count", 1e308, "360"),
        ("gain_deg_per_count", -361.0, "360"),
        ("offset_deg", 2e5, "100000"),
    ],
)
def test_a_finite_but_absurd_gain_or_offset_is_refused(field, value, bound):
    args = {"gain_deg_per_count": np.ones(N_SENSORS), "offset_deg": np.zeros(N_SENSORS)}
    args[field] = args[field].copy()
    args[field][4] = value
    with pytest.raises(CalibrationError) as info:
        Calibration(**args)
    assert str(info.value) == (
        f"calibration {field}[4] is {value!r}; expected at most {bound} in magnitude"
    )
