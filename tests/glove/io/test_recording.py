"""Recording files (.npz v1): exact round-trips and every bad-file case, named in the error."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from glove.calibration import Calibration
from glove.errors import RecordingError
from glove.gaps import Gap, StreamGaps
from glove.io.recording import FORMAT_NAME, NO_LABEL, Phase, Recording, load_recording
from glove.layout import N_SENSORS
from glove.sample import GloveSample
from tests.support.glove_fixtures import (
    assert_damage_is_refused,
    assert_recordings_equal,
    assert_same_file_but_its_digest,
    recordings,
    simple_recording,
)

# pickle.dumps({"t": [0.0]}) written out, so the project never imports pickle (no pickle
# anywhere).
PICKLED_DICT = (
    b"\x80\x04\x95\x14\x00\x00\x00\x00\x00\x00\x00}\x94\x8c\x01t\x94]\x94G"
    b"\x00\x00\x00\x00\x00\x00\x00\x00as."
)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(recordings())
def test_save_then_load_is_exact(tmp_path, rec):
    path = rec.save(tmp_path / "r")
    assert path.name == "r.npz"
    assert_recordings_equal(rec, load_recording(path))


def test_arrays_are_read_only_copies():
    angles = np.zeros((3, N_SENSORS))
    rec = Recording(t=[0, 1, 2], angles=angles, button=[0, 1, 0])
    angles[0, 0] = 5
    assert rec.angles[0, 0] == 0
    with pytest.raises(ValueError):
        rec.angles[0, 0] = 1
    assert rec.button.dtype == bool and rec.label.tolist() == [NO_LABEL] * 3


def test_from_samples_builds_labels_and_class_names():
    samples = [GloveSample(0.015 * i, np.full(N_SENSORS, float(i)), i == 1) for i in range(4)]
    rec = Recording.from_samples(samples, labels=["a", None, "b", "a"], user=2)
    assert rec.class_names == ("a", "b")
    assert [rec.label_of(i) for i in range(4)] == ["a", None, "b", "a"]
    assert rec.user.tolist() == [2] * 4 and rec.button.tolist() == [False, True, False, False]
    assert list(rec.samples()) == samples


def test_concatenate_restarts_time_and_merges_classes():
    a, b = simple_recording(20, seed=1), simple_recording(10, seed=2)
    b = Recording(
        t=b.t + 5, angles=b.angles, button=b.button, label=np.full(10, 0), class_names=("open",)
    )
    c = Recording.concatenate([a, b])
    assert len(c) == 30 and c.class_names == ("fist", "open")
    assert c.t[20] == pytest.approx(a.t[-1] + a.period_s)
    assert {c.label_of(i) for i in range(20, 30)} == {"open"}
    assert c.raw is None  # b has no raw bytes


def test_select_keeps_the_header():
    rec = simple_recording(40)
    sub = rec.select(rec.label == 0)
    assert len(sub) == int(np.sum(rec.label == 0)) and sub.class_names == rec.class_names
    assert sub.calibration == rec.calibration and sub.meta == rec.meta


def test_has_truth():
    assert simple_recording(10).has_truth
    assert not Recording(t=[0.0], angles=np.zeros((1, N_SENSORS)), button=[False]).has_truth


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        ({"angles": np.zeros((2, 21))}, r"angles must have shape \(2, 22\), got \(2, 21\)"),
        ({"t": [1.0, 0.5]}, r"t must not decrease, but t\[1\]=0.5 < t\[0\]=1.0"),
        ({"t": [0.0, np.nan]}, r"t\[1\] is not finite"),
        ({"label": [0, 5]}, r"label\[1\]=5 is not -1 or an index into the 1 class names"),
        ({"phase": [1, 9]}, r"phase\[1\]=9 is not one of \[0, 1, 2, 3\]"),
        ({"period_s": 0.0}, r"period_s must be a positive number of seconds, got 0.0"),
        (
            {"raw": np.zeros((2, N_SENSORS), np.int64)},
            r"raw must be uint8 of shape \(2, 22\), got int64",
        ),
        ({"meta": {"x": object()}}, r"meta must be JSON-serialisable"),
    ],
)
def test_invalid_recordings_are_refused_with_the_field_named(kw, msg):
    base = {
        "t": [0.0, 0.015],
        "angles": np.zeros((2, N_SENSORS)),
        "button": [0, 0],
        "class_names": ("a",),
    }
    with pytest.raises(RecordingError, match=msg):
        Recording(**{**base, **kw})


def test_nan_angle_names_sample_and_channel():
    angles = np.zeros((3, N_SENSORS))
    angles[2, 7] = np.nan
    with pytest.raises(
        RecordingError, match=r"angles\[2, 7\] is not finite \(sample 2, channel 7\)"
    ):
        Recording(t=[0, 1, 2], angles=angles, button=[0, 0, 0])


# ------------------------------------------------------------------------------------ bad files
def _arrays(rec: Recording) -> dict:
    return {
        "header": np.frombuffer(json.dumps(rec.header()).encode(), np.uint8),
        "t": rec.t,
        "angles": rec.angles,
        "button": rec.button,
        "label": rec.label,
        "phase": rec.phase,
        "user": rec.user,
    }


def _write(path, **arrays):
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    return path


def _header(**changes):
    h = simple_recording(5).header()
    h.update(changes)
    return np.frombuffer(json.dumps(h).encode(), np.uint8)


def _bad_files(tmp_path):
    rec = simple_recording(5)
    ok = _arrays(rec)
    nan = rec.angles.copy()
    nan[3, 4] = np.nan
    good = tmp_path / "good.npz"
    rec.save(good)
    data = good.read_bytes()
    return {
        "missing array": (
            _write(tmp_path / "m.npz", **{k: v for k, v in ok.items() if k != "label"}),
            r"m\.npz: missing array 'label'; not a glove-teleop-recording file\?",
        ),
        "wrong shape": (
            _write(tmp_path / "s.npz", **{**ok, "angles": rec.angles[:, :21]}),
            r"s\.npz: array 'angles' must have shape \(5, 22\), got \(5, 21\)",
        ),
        "wrong length": (
            _write(tmp_path / "l.npz", **{**ok, "button": rec.button[:4]}),
            r"l\.npz: array 'button' must have shape \(5,\), got \(4,\)",
        ),
        "nan": (
            _write(tmp_path / "n.npz", **{**ok, "angles": nan}),
            r"n\.npz: angles\[3, 4\] is not finite \(sample 3, channel 4\)",
        ),
        "unknown version": (
            _write(tmp_path / "v.npz", **{**ok, "header": _header(version=2)}),
            r"v\.npz: unknown recording version 2; this build reads version 1",
        ),
        "other format": (
            _write(tmp_path / "f.npz", **{**ok, "header": _header(format="other")}),
            rf"f\.npz: header format is 'other', expected '{FORMAT_NAME}'",
        ),
        "header not json": (
            _write(tmp_path / "h.npz", **{**ok, "header": np.frombuffer(b"{nope", np.uint8)}),
            r"h\.npz: header is not UTF-8 JSON",
        ),
        "class names not a list": (
            _write(tmp_path / "c.npz", **{**ok, "header": _header(class_names="ab")}),
            r"c\.npz: header class_names must be a list of strings, got 'ab'",
        ),
        "bad gaps": (
            _write(tmp_path / "g.npz", **{**ok, "header": _header(gaps={"count": -2})}),
            r"g\.npz: header gaps.count must be a non-negative integer, got -2",
        ),
        "bad calibration": (
            _write(
                tmp_path / "k.npz",
                **{**ok, "header": _header(calibration={"gain_deg_per_count": [1]})},
            ),
            r"k\.npz: header calibration: missing field\(s\) offset_deg",
        ),
        "float labels": (
            _write(tmp_path / "d.npz", **{**ok, "label": rec.label.astype(np.float64)}),
            r"d\.npz: array 'label' has dtype float64, expected a i-kind array",
        ),
        "pickled payload": (
            _write(tmp_path / "p.npz", **{**ok, "meta": np.array([{"a": 1}], dtype=object)}),
            r"p\.npz: holds a pickled \(object\) payload, which is refused",
        ),
        "truncated": (
            _bytes(tmp_path / "t.npz", data[: len(data) // 2]),
            r"t\.npz: not a readable \.npz recording",
        ),
        "not a zip": (
            _bytes(tmp_path / "z.npz", b"hello, not a zip\n"),
            r"z\.npz: not a readable \.npz recording \(not a zip archive\)",
        ),
        "empty file": (
            _bytes(tmp_path / "e.npz", b""),
            r"e\.npz: not a readable \.npz recording \(an empty file\)",
        ),
        "pickle file": (
            _bytes(tmp_path / "pk.npz", PICKLED_DICT),
            r"pk\.npz: not a readable \.npz recording \(a pickle, which is refused\)",
        ),
    }


def _bytes(path, data):
    path.write_bytes(data)
    return path


CASES = [
    "missing array",
    "wrong shape",
    "wrong length",
    "nan",
    "unknown version",
    "other format",
    "header not json",
    "class names not a list",
    "bad gaps",
    "bad calibration",
    "float labels",
    "pickled payload",
    "truncated",
    "not a zip",
    "empty file",
    "pickle file",
]


@pytest.mark.parametrize("case", CASES)
def test_bad_file_is_refused_with_a_message_and_left_untouched(tmp_path, case):
    path, msg = _bad_files(tmp_path)[case]
    before = path.read_bytes()
    with pytest.raises(RecordingError, match=msg):
        load_recording(path)
    assert path.read_bytes() == before


def test_missing_file_and_folders(tmp_path):
    with pytest.raises(RecordingError, match=r"nope\.npz: no such recording file"):
        load_recording(tmp_path / "nope.npz")
    with pytest.raises(RecordingError, match=r"is a folder, expected a recording file \(\.npz\)"):
        load_recording(tmp_path)
    (tmp_path / "r.npz.partial").mkdir()
    with pytest.raises(
        RecordingError,
        match=r"side folder of an interrupted recording; recover it with `glove-teleop info",
    ):
        load_recording(tmp_path / "r.npz.partial")


def test_a_pickle_inside_a_zip_with_the_right_names_is_refused(tmp_path):
    path = tmp_path / "evil.npz"
    ok = _arrays(simple_recording(3))
    _write(path, **{**ok, "t": np.array([0.0, "x", None], dtype=object)})
    assert "t.npy" in zipfile.ZipFile(path).namelist()
    with pytest.raises(RecordingError, match="pickled"):
        load_recording(path)


def test_save_is_atomic_an_error_midway_keeps_the_old_file(tmp_path, monkeypatch):
    path = simple_recording(5, seed=1).save(tmp_path / "r.npz")
    before = path.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        simple_recording(8, seed=2).save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["r.npz"]


def test_save_into_a_missing_folder_is_a_recording_error(tmp_path):
    with pytest.raises(RecordingError, match=r"folder .*no-such does not exist"):
        simple_recording(3).save(tmp_path / "no-such" / "r.npz")


def test_empty_recording_round_trips(tmp_path):
    rec = Recording(t=[], angles=np.zeros((0, N_SENSORS)), button=[])
    back = load_recording(rec.save(tmp_path / "e.npz"))
    assert len(back) == 0 and back.duration_s == 0.0


def test_phase_values_and_calibration_survive(tmp_path):
    rec = simple_recording(30)
    back = load_recording(rec.save(tmp_path / "x.npz"))
    assert set(back.phase.tolist()) == {Phase.HOLD, Phase.TRANSITION}
    assert back.calibration == Calibration.default()


def test_damaged_recording_files_raise_recording_error(tmp_path):
    data = simple_recording(30, seed=7).save(tmp_path / "good.npz").read_bytes()
    refused = assert_damage_is_refused(
        data, load_recording, RecordingError, tmp_path, n=400, seed=2024
    )
    assert refused > 300


def test_a_value_flip_under_valid_crcs_never_loads_as_another_recording(tmp_path):
    # before content digests, a member flipped and re-zipped (valid CRCs) loaded as a valid
    # recording of other values; now a mutant loads only with the original content (a flip in
    # the zip's own bookkeeping) or, its digest key itself damaged, as an unchecked old file
    from tests.support.glove_fixtures import damaged_copies

    original = simple_recording(30, seed=7)
    data = original.save(tmp_path / "good.npz").read_bytes()
    path = tmp_path / "m.npz"
    loaded = 0
    for _what, mutant in damaged_copies(data, 300, seed=5):
        path.write_bytes(mutant)
        try:
            back = load_recording(path)
        except RecordingError:
            continue
        loaded += 1
        with np.load(path) as z:
            digested = b'"sha256"' in z["header"].tobytes()
        if digested:
            assert_recordings_equal(back, original)
    assert loaded < 15


@pytest.mark.slow
def test_two_thousand_damaged_recordings_raise_recording_error(tmp_path):
    # the fault campaign: no traceback in 2 000 mutants (truncations, flips, re-zipped members)
    data = simple_recording(30, seed=8).save(tmp_path / "good.npz").read_bytes()
    refused = assert_damage_is_refused(
        data, load_recording, RecordingError, tmp_path, n=2000, seed=2026
    )
    assert refused > 1500


def test_a_recording_written_before_the_archive_helper_loads_as_before():
    # tests/glove/io/data/recording_v1.npz was written by the code before glove.io.archive
    # (simple_recording(20, seed=4).save(...)); reading it and writing it again gives the same
    # bytes.
    path = Path(__file__).parent / "data" / "recording_v1.npz"
    rec = load_recording(path)
    assert_recordings_equal(rec, simple_recording(20, seed=4))
    assert rec.gaps is None  # not recorded, which is not "no gaps"


def test_resaving_an_old_recording_gives_the_same_bytes(tmp_path):
    path = Path(__file__).parent / "data" / "recording_v1.npz"
    again = load_recording(path).save(tmp_path / "again.npz")
    assert_same_file_but_its_digest(again, path)


@pytest.mark.parametrize(
    ("member", "value", "msg"),
    [
        # a plain cast would wrap: phase 257 -> 1 (HOLD), label 65535 -> -1 (no label)
        (
            "phase",
            np.array([0, 0, 257, 0, 0], np.int64),
            r"phase\[2\]=257 is outside the range of uint8 \(0 to 255\)",
        ),
        (
            "label",
            np.array([0, 65535, 0, 0, 0], np.int64),
            r"label\[1\]=65535 is outside the range of int16",
        ),
        (
            "user",
            np.array([0, 0, 0, 0, 2**40], np.int64),
            r"user\[4\]=1099511627776 is outside the range of int32",
        ),
    ],
)
def test_integer_fields_are_checked_against_their_dtype_before_the_cast(
    tmp_path, member, value, msg
):
    arrays = _arrays(simple_recording(5))
    arrays[member] = value
    path = _write(tmp_path / "wrap.npz", **arrays)
    with pytest.raises(RecordingError, match=rf"^{tmp_path}/wrap\.npz: {msg}"):
        load_recording(path)


@pytest.mark.parametrize("period", [1e308, 1.5, -0.01])
def test_period_s_must_lie_in_0_to_1_s(tmp_path, period):
    arrays = _arrays(simple_recording(5))
    arrays["header"] = _header(period_s=period)
    path = _write(tmp_path / "p.npz", **arrays)
    with pytest.raises(RecordingError) as info:
        load_recording(path)
    assert str(info.value) == (
        f"{path}: period_s must be a positive number of seconds, got {period!r} (expected (0, 1] s)"
    )


def test_the_constructor_refuses_wrapping_and_fractional_integer_fields():
    base = {"t": [0.0, 0.015], "angles": np.zeros((2, N_SENSORS)), "button": [0, 0]}
    with pytest.raises(RecordingError, match=r"phase\[1\]=257 is outside the range of uint8"):
        Recording(**base, phase=np.array([0, 257]))
    with pytest.raises(RecordingError, match=r"label\[1\]=0\.5 is not an integer"):
        Recording(**base, class_names=("a",), label=np.array([0.0, 0.5]))


GAPS = StreamGaps(2, 1, 0.3, 0.315, 1, (Gap(7, 0.12, 0.3, 0, True), Gap(20, 0.33, 0.015, 1, False)))


def test_gaps_round_trip_and_an_absent_or_null_field_reads_as_not_recorded(tmp_path):
    import dataclasses

    rec = dataclasses.replace(simple_recording(30), gaps=GAPS)
    back = load_recording(rec.save(tmp_path / "g.npz"))
    assert back.gaps == GAPS and back.header()["gaps"]["first"][0]["silence"] is True
    assert "gaps" not in simple_recording(30).header()  # not written when not recorded
    null = _write(
        tmp_path / "n.npz", **{**_arrays(simple_recording(5)), "header": _header(gaps=None)}
    )
    assert load_recording(null).gaps is None


def test_select_keeps_the_gaps_and_concatenate_joins_them():
    import dataclasses

    a = dataclasses.replace(simple_recording(30), gaps=GAPS)
    assert a.select(slice(0, 10)).gaps == GAPS
    joined = Recording.concatenate([a, a]).gaps
    assert (
        joined is not None
        and joined.count == 4
        and [g.index for g in joined.first]
        == [
            7,
            20,
            37,
            50,
        ]
    )
    assert Recording.concatenate([a, simple_recording(5)]).gaps is None


def test_gaps_must_be_a_stream_gaps():
    with pytest.raises(RecordingError, match="gaps must be a StreamGaps or None, got dict"):
        Recording(t=[0.0], angles=np.zeros((1, N_SENSORS)), button=[False], gaps={"count": 1})
