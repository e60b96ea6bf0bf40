"""``glove-teleop simulate``: writes a labelled recording; --stats prints the spread table; bad
input exits 2 with one line naming the problem."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.io.recording import Phase, load_recording
from teleop.cli.main import main


def test_writes_a_recording_with_ground_truth(tmp_path, capsys):
    out = tmp_path / "sim.npz"
    rc = main(
        [
            "simulate",
            "--out",
            str(out),
            "--users",
            "1,3",
            "--reps",
            "2",
            "--seed",
            "4",
            "--json",
            str(tmp_path / "s.json"),
            "--quiet",
        ]
    )
    assert rc == 0
    stdout = capsys.readouterr().out
    assert (
        f"wrote {out}" in stdout
        and "users 1,3" in stdout
        and "paper-test (20 steps per user)" in stdout
    )
    rec = load_recording(out)
    assert set(np.unique(rec.user).tolist()) == {1, 3}
    assert rec.meta["seed"] == 4 and rec.meta["script"] == "paper-test"
    assert set(np.unique(rec.phase).tolist()) == {Phase.HOLD, Phase.TRANSITION, Phase.REST}
    assert {rec.class_names[k] for k in np.unique(rec.label[rec.label >= 0])} == {
        f"G{i}" for i in range(1, 11)
    }
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["samples"] == len(rec) and summary["users"] == [1, 3]


def test_same_seed_same_file_bytes(tmp_path):
    for name in ("a", "b"):
        assert (
            main(
                [
                    "simulate",
                    "--out",
                    str(tmp_path / name),
                    "--script",
                    "test4",
                    "--reps",
                    "1",
                    "--quiet",
                ]
            )
            == 0
        )
    a, b = load_recording(tmp_path / "a.npz"), load_recording(tmp_path / "b.npz")
    assert np.array_equal(a.angles, b.angles) and np.array_equal(a.t, b.t) and a.meta == b.meta
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_config_override_inline_and_from_file(tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"users_calibrated": True, "noise_std_deg": 0.0}))
    assert (
        main(
            [
                "simulate",
                "--out",
                str(tmp_path / "r.npz"),
                "--reps",
                "1",
                "--config",
                str(cfg),
                "--quiet",
            ]
        )
        == 0
    )
    rec = load_recording(tmp_path / "r.npz")
    assert rec.meta["config"]["users_calibrated"] is True and rec.calibration.user == "sim-user-1"
    assert (
        main(
            [
                "simulate",
                "--out",
                str(tmp_path / "q.npz"),
                "--reps",
                "1",
                "--config",
                '{"transition_s": 0.3}',
                "--quiet",
            ]
        )
        == 0
    )
    assert load_recording(tmp_path / "q.npz").meta["config"]["transition_s"] == 0.3


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--users", "1,x"], "--users '1,x': expected comma-separated user ids"),
        (["--users", "0"], "--users '0': expected user ids >= 1"),
        (["--users", "2,2"], "a user id is repeated"),
        (["--script", "nope"], "unknown script 'nope'; valid names: paper-test"),
        (["--reps", "0"], "--reps 0: expected a whole number >= 1"),
        (["--config", '{"nois": 1}'], "--config: unknown SimConfig field(s) ['nois']"),
        (["--config", "{bad"], "--config: not valid JSON"),
        (["--config", "missing.json"], "--config missing.json: no such file"),
        (
            ["--config", '{"noise_std_deg": -1}'],
            "SimConfig.noise_std_deg: expected a finite number >= 0",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, args, message):
    out = tmp_path / "x.npz"
    assert main(["simulate", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists() and not list(tmp_path.iterdir())


def test_out_dot_csv_writes_the_csv_export(tmp_path, capsys):
    from glove.io.csv_io import load_csv

    out = tmp_path / "t.csv"
    assert main(["simulate", "--out", str(out), "--reps", "1", "--quiet"]) == 0
    assert f"wrote {out}:" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]  # not t.csv.npz
    assert out.read_text(encoding="utf-8").startswith("# ")  # the CSV header line
    rec = load_csv(out)
    assert len(rec) > 0 and rec.has_truth and rec.meta["script"] == "paper-test"


@pytest.mark.parametrize("name", ["t.txt", "t.npz.bak", "t.NPZ"])
def test_out_with_another_suffix_is_refused_with_one_line(tmp_path, capsys, name):
    out = tmp_path / name
    assert main(["simulate", "--out", str(out), "--reps", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"glove-teleop simulate: error: --out {out}: expected a .npz recording")
    assert err.count("\n") == 1 and not list(tmp_path.iterdir())


def test_needs_out_or_stats(capsys):
    assert main(["simulate"]) == 2
    assert "give --out FILE (and/or --stats)" in capsys.readouterr().err


def test_out_folder_must_exist(tmp_path, capsys):
    assert main(["simulate", "--out", str(tmp_path / "no" / "x.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_stats_with_a_missing_data_file_exits_2(tmp_path, capsys):
    assert main(["simulate", "--stats", "--data", str(tmp_path / "none.csv")]) == 2
    assert "no such UC2017 file" in capsys.readouterr().err


def test_stats_prints_the_fitted_versus_real_table(tmp_path, capsys):
    assert main(["simulate", "--stats", "--json", str(tmp_path / "s.json")]) == 0
    out = capsys.readouterr().out
    assert (
        "| channel | within real | within sim | ratio | between real | between sim | ratio |" in out
    )
    assert out.count("\n| ") >= 22 and "| little_dip |" in out
    assert "figures within a factor of 1.5" in out
    stats = json.loads((tmp_path / "s.json").read_text())["stats"]
    assert len(stats["within_ratio"]) == 22
    assert 0.8 < stats["louo_nearest_mean_accuracy"]["real"] < 0.95
    assert stats["kurtosis"]["real"] > 3 and stats["kurtosis"]["sim"] > 3  # both heavy-tailed


def test_another_library_simulates_and_trains_with_its_own_gesture_names(tmp_path, capsys):
    """The six-gesture example's library: simulate labels with its names, train learns them."""
    from pathlib import Path

    lib = Path(__file__).resolve().parents[2] / "docs" / "examples" / "six-gestures"
    lib = lib / "handshapes.json"
    out = tmp_path / "six.npz"
    argv = ["simulate", "--out", str(out), "--handshapes", str(lib), "--script", "training-all"]
    assert main([*argv, "--reps", "3", "--quiet", "--json", str(tmp_path / "s.json")]) == 0
    rec = load_recording(out)
    names = ("flat_bend", "v_sign", "horns", "thumb_up", "hook", "index_down")
    assert rec.class_names == names and rec.meta["handshapes"]["name"] == "six-gestures"
    assert {rec.class_names[k] for k in np.unique(rec.label[rec.label >= 0])} == set(names)
    assert json.loads((tmp_path / "s.json").read_text())["handshapes"]["gestures"] == list(names)
    model = tmp_path / "six_model.npz"
    argv = ["train", "--data", str(out), "--out", str(model), "--epochs", "20", "--quiet"]
    assert main([*argv, "--gestures", "flat_bend,hook"]) == 0
    from spotting.spotter import Spotter

    assert Spotter.load(model).gesture_classes == ("flat_bend", "hook")
    capsys.readouterr()
    # the paper's ten-gesture scripts need G1-G10; --stats is of the shipped library
    assert main(["simulate", "--out", str(out), "--handshapes", str(lib), "--quiet"]) == 2
    assert "the paper's scripts" in capsys.readouterr().err
    assert main(["simulate", "--stats", "--handshapes", str(lib)]) == 2


def test_a_negative_seed_is_refused_by_the_parser(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["simulate", "--out", str(tmp_path / "x.npz"), "--seed", "-3"])
    assert e.value.code == 2
    assert "argument --seed: expected a non-negative integer, got '-3'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"[" * 100_000, "not valid JSON (nested too deeply)"),
        (
            b'{"noise_std_deg": 0.5, "x": "\xff"}',
            "not valid JSON (not UTF-8 text: byte 29: invalid start byte)",
        ),
        (b'{"noise_std_deg": ' + b"9" * 4400 + b"}", "not valid JSON (integer 99999"),
        (b'{"noise_std_deg": 1' + b"0" * 400 + b"}", "not valid JSON (integer 10000"),
        (b'{"noise_std_deg": NaN}', "not valid JSON (NaN is not a JSON number)"),
        (b'{"noise_std_deg": "\\ud800"}', "holds a lone surrogate"),
    ],
)
def test_a_hostile_config_file_exits_2_with_one_line(tmp_path, capsys, content, message):
    cfg = tmp_path / "cfg"
    cfg.mkdir()
    (cfg / "c.json").write_bytes(content)
    out = tmp_path / "x.npz"
    assert main(["simulate", "--out", str(out), "--config", str(cfg / "c.json")]) == 2
    err = capsys.readouterr().err
    assert f"--config {cfg / 'c.json'}: " in err and message in err and err.count("\n") == 1
    assert not out.exists()


def test_a_fifo_given_as_config_is_refused_without_blocking(tmp_path, capsys):
    import os

    os.mkfifo(tmp_path / "pipe")
    assert (
        main(["simulate", "--out", str(tmp_path / "x.npz"), "--config", str(tmp_path / "pipe")])
        == 2
    )
    assert "is not a regular file (a FIFO" in capsys.readouterr().err


def test_byte_flipped_config_files_load_or_are_one_input_error(tmp_path):
    # the fault campaign: 224 of 2 000 flipped configs raised a traceback (UnicodeDecodeError)
    from glove.sim.config import SimConfig
    from teleop.cli.common import INPUT_ERRORS
    from teleop.cli.simulate import _config

    good = json.dumps(SimConfig().to_dict()).encode()
    rng = np.random.default_rng(2026)
    path = tmp_path / "c.json"
    refused = 0
    for _ in range(400):
        b = bytearray(good)
        for _ in range(int(rng.integers(1, 4))):
            b[int(rng.integers(0, len(b)))] ^= 1 << int(rng.integers(0, 8))
        path.write_bytes(bytes(b))
        try:
            _config(str(path))
        except INPUT_ERRORS as exc:
            assert str(exc).startswith(f"--config {path}: ") and "\n" not in str(exc)
            refused += 1
        except Exception as exc:  # noqa: BLE001 - the point: nothing else may escape
            raise AssertionError(f"{bytes(b)!r}: {type(exc).__name__}: {exc}") from exc
    assert refused > 200


@settings(max_examples=80, deadline=None)
@given(
    field=st.sampled_from(["noise_std_deg", "tremor_hz", "style_std_deg", "period_s", "nois"]),
    value=st.sampled_from(
        [
            "9" * 4400,
            "1" + "0" * 400,
            "1e400",
            "NaN",
            "Infinity",
            '"\\ud800"',
            "null",
            "[]",
            "[" * 3000 + "]" * 3000,
            '"x"',
            "-1",
            "0",
            "true",
            "[1, 2]",
            "{}",
            "[1e308, 1e308]",
        ]
    ),
)
def test_fuzzed_simulator_config_is_a_config_or_one_input_error(tmp_path_factory, field, value):
    from teleop.cli.common import INPUT_ERRORS
    from teleop.cli.simulate import _config

    path = tmp_path_factory.mktemp("cfg") / "c.json"
    path.write_text('{"' + field + '": ' + value + "}", encoding="utf-8")
    for arg in (str(path), path.read_text(encoding="utf-8")):  # a file, and inline
        try:
            _config(arg)
        except INPUT_ERRORS as exc:
            assert "--config" in str(exc) and "\n" not in str(exc)
