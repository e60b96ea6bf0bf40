"""File strings reach the terminal escaped: a crafted recording can neither clear the screen, nor
reorder or fake a line of output, nor crash the print with a lone surrogate."""

from __future__ import annotations

import dataclasses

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


@pytest.fixture
def crafted(tmp_path):
    rec = simple_recording(60, seed=1)
    rec = dataclasses.replace(rec, source=NASTY, class_names=(NASTY, *rec.class_names[1:]))
    return rec.save(tmp_path / "crafted.npz")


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
