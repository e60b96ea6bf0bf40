"""File strings reach the terminal escaped: a crafted recording can neither clear the screen, nor
reorder or fake a line of output, nor crash the print with a lone surrogate."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from teleop.cli.common import printable
from teleop.cli.main import main
from tests.support.glove_fixtures import simple_recording

NASTY = "G1\x1b[2J\x1b]0;owned\x07\u202eevil\u2066\x9b\ud800"


def test_printable_escapes_what_a_terminal_acts_on_and_keeps_the_rest():
    assert printable("G1 plain, äöü → ✓") == "G1 plain, äöü → ✓"
    out = printable(NASTY)
    assert out == "G1\\x1b[2J\\x1b]0;owned\\x07\\u202eevil\\u2066\\x9b\\ud800"
    out.encode("utf-8")  # no lone surrogate left
    assert printable("a\nb\tc") == "a\nb\tc"
    assert printable("a\nb\tc\r", one_line=True) == "a\\x0ab\\x09c\\x0d"


# A lone surrogate is refused when a recording is made or loaded (glove.validation); the rest of
# NASTY loads and is printed escaped.
LOADABLE = NASTY.replace("\ud800", "")


@pytest.fixture
def crafted(tmp_path):
    rec = simple_recording(60, seed=1)
    rec = dataclasses.replace(rec, source=LOADABLE, class_names=(LOADABLE, *rec.class_names[1:]))
    return rec.save(tmp_path / "crafted.npz")


@pytest.mark.parametrize("field", ["source", "class_names"])
def test_a_lone_surrogate_in_a_header_is_one_escaped_error_not_a_crash(tmp_path, capsys, field):
    path = simple_recording(20, seed=1).save(tmp_path / "s.npz")
    with np.load(path) as z:
        arrays = dict(z)
    header = json.loads(arrays["header"].tobytes())
    header[field] = "\ud800" if field == "source" else ["\ud800", "open"]
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)  # "\\ud800" in JSON
    np.savez(path, **arrays)
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds a lone surrogate" in err and "\\ud800" in err
    _clean(err)


def _clean(text: str) -> None:
    assert "\x1b" not in text and "\u202e" not in text and "\x9b" not in text
    assert "\ud800" not in text


def test_info_prints_a_crafted_header_escaped(crafted, capsys):
    assert main(["info", str(crafted)]) == 0
    out = capsys.readouterr().out
    _clean(out)
    assert "source G1\\x1b[2J" in out and "\\u202eevil" in out


def test_an_error_quoting_a_file_is_one_escaped_line(crafted, tmp_path, capsys):
    iv = tmp_path / "iv.csv"
    iv.write_text("0.0,0.5,G1\n")
    # a non-gesture the intervals do not name is quoted back in the error
    rc = main(
        ["label", str(crafted), "--intervals", str(iv), "--out", str(tmp_path / "o")]
        + ["--nongesture", "X\nfake line\x1b[2J"]
    )
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    _clean(err)
    assert "X\\x0afake line\\x1b[2J" in err
