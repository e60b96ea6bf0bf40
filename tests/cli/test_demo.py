"""``glove-teleop demo``: a real pick-place run (spotter trained, then cached), and bad input."""

from __future__ import annotations

import json

import pytest

from teleop.cli.main import main

SUMMARY_KEYS = {
    "task_success",
    "placement_error_m",
    "intended_gestures",
    "reported_gestures",
    "substitutions",
    "insertions",
    "deletions",
    "corrections",
    "realtime_factor",
    "wall_s",
    "seed",
    "user",
}


@pytest.mark.slow  # ~12 s of CPU, but over 30 s on a loaded machine
def test_pick_place_succeeds_writes_its_files_and_caches_the_spotter(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["demo", "--out", str(out), "--task", "pick-place", "--quiet"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(doc)
    assert doc["task_success"] and doc["placement_error_m"] < 0.02
    assert doc["spotter_trained"] and doc["seed"] == 0 and doc["user"] == 1
    assert (out / "demo.rrd").stat().st_size > 0 and (out / "spotter.npz").is_file()
    text = capsys.readouterr().out
    assert "SUCCESS" in text and f"rerun {out / 'demo.rrd'}" in text
    # the second run loads the spotter and gives the same session
    assert main(["demo", "--out", str(out), "--task", "pick-place", "--json", "-", "--quiet"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert not again["spotter_trained"]
    assert again["placement_error_m"] == doc["placement_error_m"]
    assert again["events"] == doc["events"]


def test_demo_is_a_subcommand_with_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for option in ("--out", "--seed", "--user", "--task", "--mode", "--json", "--quiet"):
        assert option in text


@pytest.mark.parametrize(
    "argv",
    [
        ["--task", "dance"],
        ["--seed", "-1"],
        ["--user", "0"],
        ["--mode", "fast"],
    ],
)
def test_bad_options_exit_2_with_one_line(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["demo", *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err


def test_an_out_that_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["demo", "--out", str(f), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a folder" in err[0]
