"""Tests of ``glove-teleop enroll`` (in-process, a small population model)."""

from __future__ import annotations

import json

import pytest

from spotting.spotter import Spotter
from teleop.cli.main import main
from tests.conftest import ENROLL_GESTURES

GESTURES = ENROLL_GESTURES


@pytest.fixture(scope="module")
def files(small_population_files):
    return small_population_files


def test_enroll_writes_an_adapted_model_and_a_json_summary(files, capsys):
    d, model, data = files
    out, js = d / "user.npz", d / "enroll.json"
    args = ["enroll", "--model", str(model), "--data", str(data), "--out", str(out)]
    assert main([*args, "--k", "1", "--json", str(js)]) == 0
    assert "enrolled" in capsys.readouterr().out
    sp = Spotter.load(out)
    assert sp.meta["enrolled"]["k"] == 1 and sp.meta["enrolled"]["gestures"] == list(GESTURES)
    summary = json.loads(js.read_text())
    assert summary["k"] == 1 and len(summary["sensor_map"]["gain"]) == 22


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--k", "0"], "--k"),
        (["--data", "missing.npz"], "no such file"),
    ],
)
def test_enroll_bad_input_exits_2_with_one_line(files, capsys, extra, message):
    d, model, data = files
    args = ["enroll", "--model", str(model), "--data", str(data), "--out", str(d / "u.npz")]
    with pytest.raises(SystemExit) if extra[0] == "--k" else _no_raise():
        rc = main([*args, *extra])
        assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_enroll_refuses_a_model_without_an_enrollment_reference(files, capsys, tmp_path):
    d, model, data = files
    sp = Spotter.load(model)
    sp.meta.pop("enrollment")
    bare = sp.save(tmp_path / "bare.npz")
    rc = main(["enroll", "--model", str(bare), "--data", str(data), "--out", str(tmp_path / "u")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "no enrollment reference" in err[0]


class _no_raise:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
