"""glove.validation: the one layer every header goes through, and the glove formats that use it.

Each header schema gets a fuzz test: one field of a valid header replaced by hostile JSON text
(integers of thousands of digits, 1e400, NaN, a lone surrogate, terminal escapes, deep nesting,
wrong types); every mutant either loads or raises the format's own error naming the file.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glove.calibration import Calibration
from glove.errors import CalibrationError, GloveError, RecordingError
from glove.io.csv_io import load_csv, save_csv
from glove.io.recording import load_recording
from glove.io.recording_writer import HEADER_FILE, RecordingWriter, recover_recording
from glove.validation import (
    check_regular_file,
    loads_json,
    printable,
    read_regular_file,
    require_float,
    require_int,
    require_list,
    require_str,
)
from tests.support.glove_fixtures import simple_recording

# JSON text a hostile file may hold where a value belongs
HOSTILE = [
    "9" * 4400,  # Python refuses to convert past 4300 digits (ValueError)
    "1" + "0" * 400,  # float() of it overflows (OverflowError)
    "-" + "9" * 30,
    "1e400",  # inf
    "NaN",
    "Infinity",
    "-Infinity",
    '"\\ud800"',  # a lone surrogate: UnicodeEncodeError on print
    '"\\u001b[2J\\u001b[H"',  # clear the screen
    '"\\u0000"',
    "[" * 3000 + "]" * 3000,  # RecursionError
    "null",
    "true",
    "5",
    "-1",
    "0.5",
    '"x"',
    "[1]",
    "{}",
    '["\\ud800"]',
    "[]",
    '{"a": [1e999]}',
]
hostile = st.sampled_from(HOSTILE) | st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=4),
    lambda inner: st.lists(inner, max_size=3)
    | st.dictionaries(st.text(max_size=3), inner, max_size=3),
    max_leaves=6,
).map(lambda v: json.dumps(v)[:5000])
FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _with_field(header: dict, field: str, text: str) -> str:
    """``header`` as JSON text with ``field`` (``a.b`` for a nested one) set to raw ``text``."""
    h = json.loads(json.dumps(header))
    *outer, last = field.split(".")
    d = h
    for k in outer:
        d = d[k]
    d[last] = "@@FIELD@@"
    return json.dumps(h).replace('"@@FIELD@@"', text)


def _loads_or_refuses(load, path: Path, error: type[Exception]) -> None:
    try:
        load(path)
    except error as exc:
        msg = str(exc)
        assert msg.startswith(str(path)), msg
        assert "\n" not in msg and printable(msg, len(msg)) == msg, repr(msg)
    except Exception as exc:  # noqa: BLE001 - the point: nothing else may escape
        raise AssertionError(f"{type(exc).__name__}: {exc}") from exc


# --- the layer itself ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("9" * 4400, "beyond ±2**63"),
        ("[" + "1" * 401 + "]", "beyond ±2**63"),
        ("9223372036854775808", "9223372036854775808"),
        ("1e400", "overflows a float"),
        ("NaN", "NaN is not a JSON number"),
        ('{"a": -Infinity}', "-Infinity is not a JSON number"),
        ("[" * 100_000, "nested too deeply"),
        ('{"x": "\\ud800"}', "holds a lone surrogate"),
        ('{"\\udfff": 1}', "holds a lone surrogate"),
        (b'{"a": "\xff"}', "not UTF-8 text: byte 7"),
    ],
)
def test_loads_json_refuses_what_python_would_crash_on_later(text, why):
    with pytest.raises(RecordingError) as info:
        loads_json(text, "f.json", RecordingError)
    assert str(info.value).startswith("f.json: not valid JSON (") and why in str(info.value)


def test_loads_json_keeps_ordinary_values():
    doc = loads_json(
        '{"a": [1, -2.5e-3, "é\\n", null, true], "b": 9223372036854775807}', "f", ValueError
    )
    assert doc == {"a": [1, -2.5e-3, "é\n", None, True], "b": 2**63 - 1}


@given(st.text())
def test_printable_never_lets_a_control_character_or_surrogate_through(s):
    out = printable(s, one_line=True)
    assert all(ord(c) >= 0x20 and not 0x7F <= ord(c) < 0xA0 for c in out)
    out.encode("utf-8")  # no surrogate left
    assert printable("\x1b[2Jok\ud800") == "\\x1b[2Jok\\ud800"


def test_field_readers_name_the_field_and_what_was_expected():
    doc = {"n": True, "x": "1", "s": "a\x1bb", "l": [], "i": 2**40}
    with pytest.raises(GloveError, match=r"^f: n is a boolean, expected an integer 0 to 9$"):
        require_int(doc, "n", "f", GloveError, lo=0, hi=9)
    with pytest.raises(GloveError, match=r"^f: i is 1099511627776, expected an integer 0 to 9$"):
        require_int(doc, "i", "f", GloveError, lo=0, hi=9)
    with pytest.raises(GloveError, match=r"f: x is the string '1', expected a finite number in"):
        require_float(doc, "x", "f", GloveError, lo=0, hi=1)
    with pytest.raises(GloveError, match=r"f: s 'a\\x1bb' holds a control character"):
        require_str(doc, "s", "f", GloveError)
    with pytest.raises(GloveError, match=r"^f: l is empty, expected at least one element$"):
        require_list(doc, "l", "f", GloveError, non_empty=True)
    with pytest.raises(GloveError, match=r"^f: missing field 'gone'$"):
        require_int(doc, "gone", "f", GloveError, lo=0, hi=9)
    assert require_int(doc, "gone", "f", GloveError, lo=0, hi=9, default=3) == 3


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.npz"
    os.mkfifo(fifo)
    with pytest.raises(GloveError, match=r"pipe\.npz: is not a regular file \(a FIFO"):
        read_regular_file(fifo, str(fifo), GloveError, max_bytes=10)
    with pytest.raises(GloveError, match=r"pipe\.npz: is not a regular file"):
        check_regular_file(fifo, str(fifo), GloveError)
    # every loader of the glove formats: one error, no hang
    for load in (load_recording, load_csv, Calibration.load):
        with pytest.raises(GloveError, match=r"pipe\.npz: is not a regular file"):
            load(fifo)


def test_an_oversized_file_is_refused_before_it_is_read(tmp_path):
    p = tmp_path / "big.json"
    p.write_bytes(b" " * 101)
    with pytest.raises(GloveError, match=r"big\.json: is 101 bytes, expected at most 100"):
        read_regular_file(p, str(p), GloveError, max_bytes=100)


def test_a_zip_bomb_is_refused_before_anything_is_decompressed(tmp_path):
    # A member whose central-directory entry declares 2.2 GB (what the campaign's 2.1 MB bomb
    # inflated to): refused from the zip directory alone. zipfile never inflates a member past
    # its declared size, so the declared sizes bound the work.
    good = simple_recording(5).save(tmp_path / "good.npz").read_bytes()
    with zipfile.ZipFile(io.BytesIO(good)) as z:
        members = {i.filename: z.read(i) for i in z.infolist()}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as out:
        for k, v in members.items():
            out.writestr(k, v)
        out.writestr("pad.npy", bytes(1 << 20))
    data = bytearray(buf.getvalue())
    entry = data.rfind(b"PK\x01\x02")  # the last central-directory entry: pad.npy
    assert data[entry + 46 : entry + 53] == b"pad.npy"
    data[entry + 24 : entry + 28] = (2_200_000_000).to_bytes(4, "little")
    bomb = tmp_path / "bomb.npz"
    bomb.write_bytes(bytes(data))
    with pytest.raises(RecordingError) as info:
        load_recording(bomb)
    total = 2_200_000_000 + sum(len(v) for v in members.values())
    assert str(info.value) == (
        f"{bomb}: members would decompress to {total} bytes, expected at most 1073741824 "
        f"(a recording file is never that large; refused before decompressing)"
    )


# --- a fuzz test per header schema --------------------------------------------------------------

RECORDING_FIELDS = [
    "source",
    "period_s",
    "class_names",
    "dropped_bytes",
    "dropped_records",
    "meta",
    "gaps",
    "calibration",
    "calibration.user",
    "calibration.gain_deg_per_count",
    "version",
]


def _npz_with_header(path: Path, good: Path, header_text: str) -> None:
    with np.load(good) as z:
        arrays = dict(z)
    arrays["header"] = np.frombuffer(header_text.encode("utf-8", "surrogatepass"), np.uint8)
    np.savez(path, **arrays)


@FUZZ
@given(field=st.sampled_from(RECORDING_FIELDS), text=hostile)
def test_fuzzed_recording_header_loads_or_is_refused(tmp_path, field, text):
    good = simple_recording(6).save(tmp_path / "good.npz")
    with np.load(good) as z:
        header = json.loads(z["header"].tobytes())
    # a crafted file need not carry a digest (it would load with a warning): the schema must hold
    del header["sha256"]
    path = tmp_path / "fuzz.npz"
    _npz_with_header(path, good, _with_field(header, field, text))
    _loads_or_refuses(load_recording, path, RecordingError)


@FUZZ
@given(field=st.sampled_from(RECORDING_FIELDS), text=hostile)
def test_fuzzed_csv_header_loads_or_is_refused(tmp_path, field, text):
    good = save_csv(simple_recording(6), tmp_path / "good.csv")
    line, _, rest = good.read_text(encoding="utf-8").partition("\n")
    header = json.loads(line[1:])
    path = tmp_path / "fuzz.csv"
    path.write_text("# " + _with_field(header, field, text) + "\n" + rest, encoding="utf-8")
    _loads_or_refuses(load_csv, path, RecordingError)


@pytest.mark.parametrize("cell", ["²", "١٣", "9" * 5000, "-1"])
def test_a_csv_phase_cell_of_unicode_digits_is_refused(tmp_path, cell):
    good = save_csv(simple_recording(3), tmp_path / "good.csv")
    head, *rows = good.read_bytes().decode("utf-8").split("\r\n")
    cols = rows[0].split(",")
    i = cols.index("phase")
    r = rows[1].split(",")
    r[i] = cell
    rows[1] = ",".join(r)
    path = tmp_path / "p.csv"
    path.write_bytes("\r\n".join([head, *rows]).encode("utf-8"))
    with pytest.raises(
        RecordingError, match=r"p\.csv, line 3, column \d+ \(phase\): expected a phase"
    ):
        load_csv(path)


def _partial(tmp_path: Path) -> Path:
    rec = simple_recording(12)
    w = RecordingWriter(tmp_path / "r", chunk_samples=5, class_names=rec.class_names, meta={"a": 1})
    for s, label, phase in zip(rec.samples(), rec.label, rec.phase, strict=True):
        w.append(s, label=rec.class_names[label] if label >= 0 else None, phase=int(phase))
    w.flush()
    return w.partial


@FUZZ
@given(
    field=st.sampled_from(
        ["source", "period_s", "meta", "calibration", "version", "class_names", "dropped_bytes"]
    ),
    text=hostile,
)
def test_fuzzed_partial_header_recovers_or_is_refused(tmp_path, field, text):
    folder = tmp_path / "r.npz.partial"
    if not folder.exists():
        _partial(tmp_path)
        (tmp_path / "good.json").write_bytes((folder / HEADER_FILE).read_bytes())
    header = json.loads((tmp_path / "good.json").read_text())
    (folder / HEADER_FILE).write_bytes(_with_field(header, field, text).encode("utf-8"))
    try:
        recover_recording(folder)
    except RecordingError as exc:
        assert str(exc).startswith(str(folder)), str(exc)
    except Exception as exc:  # noqa: BLE001
        raise AssertionError(f"{type(exc).__name__}: {exc}") from exc


@pytest.mark.parametrize("value", ["null", '"x"', "[1]", "9" * 4400])
def test_a_partial_header_period_or_meta_of_the_wrong_type_is_one_error(tmp_path, value):
    folder = _partial(tmp_path)
    header = json.loads((folder / HEADER_FILE).read_text())
    field = "meta" if value == "[1]" else "period_s"
    (folder / HEADER_FILE).write_text(_with_field(header, field, value))
    with pytest.raises(RecordingError, match=rf"{folder}/header\.json: "):
        recover_recording(folder)


@FUZZ
@given(field=st.sampled_from(["user", "gain_deg_per_count", "offset_deg"]), text=hostile)
def test_fuzzed_calibration_file_loads_or_is_refused(tmp_path, field, text):
    path = tmp_path / "c.json"
    path.write_text(_with_field(Calibration.default().to_dict(), field, text), encoding="utf-8")
    _loads_or_refuses(Calibration.load, path, CalibrationError)


def test_a_surrogate_or_a_huge_integer_never_reaches_a_saved_recording(tmp_path):
    rec = simple_recording(3)
    with pytest.raises(RecordingError, match="class_names\\[0\\] .* holds a lone surrogate"):
        dataclasses.replace(rec, class_names=("\ud800", "open"))
    with pytest.raises(RecordingError, match="meta would not load back"):
        dataclasses.replace(rec, meta={"n": 10**30})


# --- a byte-flip test per text format -----------------------------------------------------------


def test_byte_flipped_csv_recordings_load_or_are_one_recording_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    good = save_csv(simple_recording(8), tmp_path / "good.csv").read_bytes()
    refused = assert_flips_are_refused(
        good, load_csv, RecordingError, tmp_path / "f.csv", n=300, seed=12
    )
    assert refused > 100


def test_byte_flipped_partial_headers_recover_or_are_one_recording_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    folder = _partial(tmp_path)
    good = (folder / HEADER_FILE).read_bytes()
    refused = assert_flips_are_refused(
        good,
        lambda _p: recover_recording(folder),
        RecordingError,
        folder / HEADER_FILE,
        n=200,
        seed=13,
        where=str(folder),
    )
    assert refused > 100


@pytest.mark.parametrize("field", ["period_s", "calibration", "class_names", "meta"])
def test_a_recording_header_that_lost_a_field_is_refused_not_defaulted(tmp_path, field):
    # a lost period_s fell back to 15 ms, a lost class_names dropped every label's meaning
    good = simple_recording(6).save(tmp_path / "good.npz")
    with np.load(good) as z:
        header = json.loads(z["header"].tobytes())
    del header["sha256"], header[field]
    path = tmp_path / "lost.npz"
    _npz_with_header(path, good, json.dumps(header))
    with pytest.raises(RecordingError) as info:
        load_recording(path)
    assert str(info.value) == (
        f"{path}: header misses field(s) {field}; every recording file carries them "
        f"(a damaged header?)"
    )


# --- the campaign's cases, one by one (issue 18) ------------------------------------------------


@pytest.mark.parametrize(
    ("field", "text", "message"),
    [
        ("meta", "9" * 4400, "not JSON (integer 99999999999999999999... beyond ±2**63)"),
        ("period_s", "1" * 401, "not JSON (integer 11111111111111111111... beyond ±2**63)"),
        ("class_names", "5", "header class_names must be a list of strings, got 5"),
        ("dropped_bytes", "Infinity", "not JSON (Infinity is not a JSON number)"),
        ("source", '"\\ud800"', "holds a lone surrogate"),
    ],
)
def test_the_campaigns_csv_headers_are_one_error_each(tmp_path, field, text, message):
    good = save_csv(simple_recording(4), tmp_path / "good.csv")
    line, _, rest = good.read_bytes().decode("utf-8").partition("\n")
    path = tmp_path / "c.csv"
    path.write_bytes(("# " + _with_field(json.loads(line[1:]), field, text) + "\n" + rest).encode())
    with pytest.raises(RecordingError) as info:
        load_csv(path)
    assert str(info.value).startswith(f"{path}, line 1: ") and message in str(info.value)


@pytest.mark.parametrize("text", ["9" * 4400, "1" * 401, "1e400"])
def test_the_campaigns_calibration_gains_are_one_error_each(tmp_path, text):
    d = Calibration.default().to_dict()
    path = tmp_path / "c.json"
    path.write_text(_with_field(d, "gain_deg_per_count", "[" + ", ".join([text] * 22) + "]"))
    with pytest.raises(CalibrationError, match=rf"^{path}: not a JSON calibration file \("):
        Calibration.load(path)
