"""Tests of ``glove-teleop train`` (in-process, small simulated data, few epochs)."""

from __future__ import annotations

import json

import pytest

from spotting.spotter import Spotter
from teleop.cli.main import main


@pytest.fixture(scope="module")
def train_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("train") / "train.npz"
    assert (
        main(
            [
                "simulate",
                "--out",
                str(path),
                "--script",
                "training",
                "--reps",
                "2",
                "--seed",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    return path


def test_train_writes_a_model_and_a_json_summary(train_file, tmp_path, capsys):
    out = tmp_path / "model.npz"
    js = tmp_path / "train.json"
    rc = main(
        [
            "train",
            "--data",
            str(train_file),
            "--out",
            str(out),
            "--preset",
            "ours",
            "--epochs",
            "60",
            "--n-lag",
            "2",
            "--seed",
            "3",
            "--json",
            str(js),
            "--quiet",
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert (
        "net 1: 10 gestures (G1, G2, G3, G4, G5, G6, G7, G8, G9, G10)" in text
        and f"wrote {out}" in text
    )
    spotter = Spotter.load(out)
    assert spotter.config.n_lag == 2 and spotter.config.seed == 3 and spotter.config.epochs == 60
    assert spotter.config.trainer == "fast" and spotter.meta["data"] == [str(train_file)]
    summary = json.loads(js.read_text())
    assert summary["model"] == str(out) and summary["summary"]["net1"]["epochs"] == 60
    assert summary["config"]["nongestures"] == "mined+random"


def test_paper_preset_with_overrides(train_file, tmp_path, capsys):
    out = tmp_path / "paper"
    rc = main(
        [
            "train",
            "--data",
            str(train_file),
            "--out",
            str(out),
            "--preset",
            "paper",
            "--epochs",
            "200",
            "--nongestures",
            "manual",
            "--min-active",
            "3",
            "--release",
            "2",
            "--gestures",
            "G5,G6,G7",
            "--quiet",
        ]
    )
    assert rc == 0
    spotter = Spotter.load(tmp_path / "paper.npz")
    assert spotter.config.trainer == "backprop" and (spotter.config.alpha, spotter.config.beta) == (
        0.1,
        0.1,
    )
    assert spotter.gesture_classes == ("G5", "G6", "G7") and spotter.nongesture_classes == (
        "NG1",
        "NG2",
        "NG3",
    )
    assert (spotter.config.min_active_k, spotter.config.release_m) == (3, 2)
    assert spotter.config.backprop_mode == "online"  # the paper preset is the per-pattern reading
    assert "net 2: 3 non-gesture classes" in capsys.readouterr().out


def test_paper_batch_preset_and_the_stillness_gate(train_file, tmp_path):
    out = tmp_path / "batch"
    argv = ["train", "--data", str(train_file), "--out", str(out), "--preset", "paper_batch"]
    assert main([*argv, "--epochs", "50", "--stillness", "3", "--quiet"]) == 0
    cfg = Spotter.load(tmp_path / "batch.npz").config
    assert cfg.backprop_mode == "batch" and cfg.trainer == "backprop"
    assert cfg.stillness_window == 3 and cfg.stillness_deg_s > 0  # fitted on the training holds


def test_switching_trainer_takes_that_trainers_default_epochs(train_file, tmp_path):
    out = tmp_path / "m.npz"
    assert (
        main(
            [
                "train",
                "--data",
                str(train_file),
                "--out",
                str(out),
                "--preset",
                "paper",
                "--trainer",
                "fast",
                "--nongestures",
                "none",
                "--quiet",
            ]
        )
        == 0
    )
    assert Spotter.load(out).config.epochs == 400


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--data", "{missing}", "--out", "{tmp}/m.npz"], "no such recording file"),
        (
            ["--data", "{train}", "--out", "{tmp}/nofolder/m.npz"],
            "--out {tmp}/nofolder/m.npz: folder {tmp}/nofolder does not exist",
        ),
        (
            ["--data", "{train}", "--out", "{tmp}/m.npz", "--n-lag", "-1"],
            "option n_lag must be an integer >= 0, got -1",
        ),
        (
            ["--data", "{train}", "--out", "{tmp}/m.npz", "--gestures", "G1,G42"],
            "gesture class(es) G42 have no hold samples",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(train_file, tmp_path, capsys, argv, message):
    fill = {"missing": str(tmp_path / "nope.npz"), "tmp": str(tmp_path), "train": str(train_file)}
    argv = [a.format(**fill) for a in argv]
    assert main(["train", *argv, "--epochs", "5", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        err.startswith("glove-teleop train: error:")
        and message.format(**fill) in err
        and "\n" not in err
    )
    assert not (tmp_path / "m.npz").exists()
