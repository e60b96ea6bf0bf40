"""glove.io.archive: the versioned .npz reader/writer every file format goes through."""

from __future__ import annotations

import json
import re
import zipfile

import numpy as np
import pytest

from glove.io.archive import (
    ArchiveSpec,
    HeaderStyle,
    content_digest,
    read_archive,
    write_archive,
)
from tests.support.glove_fixtures import assert_damage_is_refused


class ToyError(Exception):
    """The caller's own error class: the helper must raise exactly this."""


JSON_SPEC = ArchiveSpec("toy", 3, "toy", required=("a",), optional=("b",))
SCALAR_SPEC = ArchiveSpec("toy", 3, "toy", required=("a",), header=HeaderStyle.SCALARS)


def _json_file(path, header=None, **arrays):
    h = {"format": "toy", "version": 3} if header is None else header
    raw = h if isinstance(h, bytes) else json.dumps(h).encode()
    np.savez(path, header=np.frombuffer(raw, np.uint8), **arrays)
    return path


@pytest.mark.parametrize("spec", [JSON_SPEC, SCALAR_SPEC], ids=["json", "scalars"])
def test_write_then_read_round_trips(tmp_path, spec):
    a = np.arange(5.0)
    header = {"note": "x"} if spec.header is HeaderStyle.JSON else None
    path = write_archive(tmp_path / "t.npz", spec, {"a": a}, ToyError, header=header)
    got = read_archive(path, spec, ToyError)
    assert got.arrays.keys() == {"a"} and got.arrays["a"].tobytes() == a.tobytes()
    assert got.header["format"] == "toy" and got.header["version"] == 3
    assert list(tmp_path.iterdir()) == [path]  # atomic: no temporary file left


def test_json_header_puts_format_and_version_first(tmp_path):
    path = write_archive(
        tmp_path / "t.npz", JSON_SPEC, {"a": np.zeros(1)}, ToyError, header={"z": 1}
    )
    with np.load(path) as z:
        text = z["header"].tobytes()
    digest = content_digest({"format": "toy", "version": 3, "z": 1}, {"a": np.zeros(1)})
    assert text == b'{"format": "toy", "version": 3, "z": 1, "sha256": "' + digest.encode() + b'"}'


@pytest.mark.parametrize(
    ("version", "msg"),
    [
        (True, r"toy version True is not an integer; this build reads version 3"),
        (3.0, r"toy version 3\.0 is not an integer"),
        ("3", r"toy version '3' is not an integer"),
        (None, r"toy version None is not an integer"),
        (4, r"unknown toy version 4; this build reads version 3"),
    ],
)
def test_only_the_integer_version_is_accepted(tmp_path, version, msg):
    path = _json_file(tmp_path / "v.npz", {"format": "toy", "version": version}, a=np.zeros(1))
    with pytest.raises(ToyError, match=r"v\.npz: " + msg):
        read_archive(path, JSON_SPEC, ToyError)


@pytest.mark.parametrize(
    ("version", "msg"),
    [
        (np.bool_(True), r"toy version True is not an integer"),
        (np.float64(3.0), r"toy version 3\.0 is not an integer"),
        (np.int64(2), r"unknown toy version 2; this build reads version 3"),
    ],
)
def test_scalar_headers_want_an_integer_version_too(tmp_path, version, msg):
    np.savez(tmp_path / "s.npz", format=np.str_("toy"), version=version, a=np.zeros(1))
    with pytest.raises(ToyError, match=msg):
        read_archive(tmp_path / "s.npz", SCALAR_SPEC, ToyError)


def test_scalar_header_format_and_members(tmp_path):
    np.savez(tmp_path / "f.npz", format=np.str_("other"), version=np.int64(3), a=np.zeros(1))
    with pytest.raises(ToyError, match=r"member 'format' is 'other', expected format 'toy'"):
        read_archive(tmp_path / "f.npz", SCALAR_SPEC, ToyError)
    np.savez(tmp_path / "n.npz", format=np.str_("toy"), a=np.zeros(1))
    with pytest.raises(ToyError, match=r"member 'version' missing or not a scalar"):
        read_archive(tmp_path / "n.npz", SCALAR_SPEC, ToyError)


@pytest.mark.parametrize(
    ("make", "msg"),
    [
        (
            lambda p, raw=raw: _json_file(p, raw, a=np.zeros(1)),
            r"header is not UTF-8 JSON",
        )
        for raw in (b"{nope", b"\xff\xfe", b"[" * 100_000)
    ]
    + [
        (
            lambda p: _json_file(p, [1, 2], a=np.zeros(1)),
            r"header is a JSON list, expected an object",
        ),
        (
            lambda p: _json_file(p, {"format": "other", "version": 3}, a=np.zeros(1)),
            r"header format is 'other', expected 'toy'",
        ),
        (lambda p: _json_file(p), r"missing array 'a'; not a toy file\?"),
        (
            lambda p: _json_file(p, a=np.zeros(1), c=np.zeros(1), d=np.zeros(1)),
            r"unexpected arrays 'c', 'd'; a toy version 3 file holds only a, b, header",
        ),
        (
            lambda p: np.savez(p, header=np.array(["x"]), a=np.zeros(1)),
            r"header must be UTF-8 JSON bytes \(1-D uint8\), got <U1 \(1,\)",
        ),
        (
            lambda p: np.savez(p, a=np.zeros(1)),
            r"missing array 'header'; not a toy file\?",
        ),
    ],
    ids=[
        "not json",
        "not utf-8",
        "nested too deep",
        "not an object",
        "other format",
        "missing member",
        "unknown members",
        "header not bytes",
        "no header",
    ],
)
def test_bad_headers_and_members_name_the_file(tmp_path, make, msg):
    path = tmp_path / "bad.npz"
    make(path)
    with pytest.raises(ToyError, match=r"bad\.npz: " + msg):
        read_archive(path, JSON_SPEC, ToyError)


def test_member_problems(tmp_path):
    bad_chars = np.array([0x110000], np.uint32).view("<U1")
    path = _json_file(tmp_path / "u.npz", a=bad_chars)
    with pytest.raises(ToyError, match=r"u\.npz: .*member 'a' holds characters beyond U\+10FFFF"):
        read_archive(path, JSON_SPEC, ToyError)
    path = _json_file(tmp_path / "p.npz", a=np.array([{"x": 1}], dtype=object))
    with pytest.raises(
        ToyError, match=r"p\.npz: holds a pickled \(object\) payload, which is refused"
    ):
        read_archive(path, JSON_SPEC, ToyError)
    path = _json_file(tmp_path / "t.npz", a=np.zeros(1))
    with zipfile.ZipFile(path, "a") as z:
        z.writestr("notes.txt", b"hello")
    with pytest.raises(ToyError, match=r"t\.npz: .*member 'notes\.txt' is not a \.npy array"):
        read_archive(path, JSON_SPEC, ToyError)


@pytest.mark.parametrize(
    ("data", "why"),
    [
        (b"", "an empty file"),
        (b"\x80\x04K\x01.", "a pickle, which is refused"),
        (b"\x93NUMPY\x01\x00", "a single .npy array"),
        (b"hello", "not a zip archive"),
        (b"PK\x03\x04broken", "File is not a zip file"),
    ],
)
def test_files_that_are_not_npz_archives(tmp_path, data, why):
    path = tmp_path / "x.npz"
    path.write_bytes(data)
    with pytest.raises(ToyError, match=r"x\.npz: not a readable \.npz toy \(" + re.escape(why)):
        read_archive(path, JSON_SPEC, ToyError)


def test_missing_file_folder_and_write_errors(tmp_path):
    with pytest.raises(ToyError, match=r"nope\.npz: no such toy file"):
        read_archive(tmp_path / "nope.npz", JSON_SPEC, ToyError)
    with pytest.raises(ToyError, match=r"is a folder, expected a toy file \(\.npz\)"):
        read_archive(tmp_path, JSON_SPEC, ToyError)
    a = {"a": np.zeros(1)}
    with pytest.raises(ToyError, match=r"folder .*no-such does not exist"):
        write_archive(tmp_path / "no-such" / "t.npz", JSON_SPEC, a, ToyError)
    with pytest.raises(ToyError, match=r"t\.npz: toy header is not JSON-serialisable"):
        write_archive(tmp_path / "t.npz", JSON_SPEC, a, ToyError, header={"x": object()})
    with pytest.raises(ValueError, match=r"header version 9 contradicts the spec"):
        write_archive(tmp_path / "t.npz", JSON_SPEC, a, ToyError, header={"version": 9})
    with pytest.raises(ValueError, match=r"do not match required \['a'\]"):
        write_archive(tmp_path / "t.npz", JSON_SPEC, {"c": np.zeros(1)}, ToyError)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("spec", [JSON_SPEC, SCALAR_SPEC], ids=["json", "scalars"])
def test_damaged_archives_raise_the_callers_error(tmp_path, spec):
    arrays = {"a": np.linspace(0, 1, 50), "b": np.array(["ab", "cd"])}
    if spec is SCALAR_SPEC:
        spec = ArchiveSpec("toy", 3, "toy", required=("a", "b"), header=HeaderStyle.SCALARS)
    path = write_archive(tmp_path / "good.npz", spec, arrays, ToyError)
    refused = assert_damage_is_refused(
        path.read_bytes(),
        lambda p: read_archive(p, spec, ToyError),
        ToyError,
        tmp_path,
        n=300,
        seed=1,
    )
    assert refused > 200


def _rezip(path, **replace):
    """``path`` with members replaced (``np.savez``: valid CRCs), as a value flip would be."""
    with np.load(path) as z:
        arrays = dict(z)
    arrays.update(replace)
    np.savez(path, **arrays)


def test_a_value_changed_under_valid_crcs_is_refused_by_the_content_digest(tmp_path):
    a = np.arange(5.0)
    path = write_archive(tmp_path / "t.npz", JSON_SPEC, {"a": a}, ToyError, header={"n": 1})
    b = a.copy()
    b[2] = np.nextafter(b[2], 9)  # one bit of one value: a valid file of another content
    _rezip(path, a=b)
    with pytest.raises(ToyError, match=r"t\.npz: content does not match its SHA-256 digest"):
        read_archive(path, JSON_SPEC, ToyError)
    path = write_archive(tmp_path / "h.npz", JSON_SPEC, {"a": a}, ToyError, header={"n": 1})
    with np.load(path) as z:
        text = z["header"].tobytes().replace(b'"n": 1', b'"n": 2')
    _rezip(path, header=np.frombuffer(text, np.uint8))
    with pytest.raises(ToyError, match=r"h\.npz: content does not match its SHA-256 digest"):
        read_archive(path, JSON_SPEC, ToyError)


def test_a_file_written_before_digests_loads_with_a_warning(tmp_path, caplog):
    path = _json_file(tmp_path / "old.npz", a=np.arange(3.0))
    with caplog.at_level("WARNING", logger="glove.io.archive"):
        got = read_archive(path, JSON_SPEC, ToyError)
    assert np.array_equal(got.arrays["a"], np.arange(3.0))
    assert f"{path}: no content digest (a toy written before digests); loaded unchecked" in (
        caplog.text
    )


@pytest.mark.parametrize("value", [5, "abc", "A" * 64])
def test_a_malformed_digest_is_refused(tmp_path, value):
    path = _json_file(
        tmp_path / "d.npz", {"format": "toy", "version": 3, "sha256": value}, a=np.zeros(1)
    )
    with pytest.raises(ToyError, match=r"d\.npz: header sha256 is .*, expected 64 lowercase hex"):
        read_archive(path, JSON_SPEC, ToyError)
