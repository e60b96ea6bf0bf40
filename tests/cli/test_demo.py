"""``glove-teleop demo``: a real pick-place run (spotter trained, then cached), and bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from teleop.cli.common import UsageError, folder_lock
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
    # the closed-loop figures (issue 16)
    "false_commands",
    "false_commands_per_hour",
    "false_motion_commands",
    "false_motion_commands_per_hour",
    "unintended_motion_m",
    "task_time_s",
    "oracle_time_s",
    "efficiency",
    "jog_speed_mps",
    "latency_ms",
    "config",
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
    assert "SUCCESS" in text and f"rerun --bind 127.0.0.1 {out / 'demo.rrd'}" in text
    # issue 9's check of the recording, and issue 10's: it carries its blueprint
    rerun = Path(sys.executable).with_name("rerun")
    rrd = str(out / "demo.rrd")
    verify = subprocess.run([str(rerun), "rrd", "verify", rrd], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    printed = subprocess.run([str(rerun), "rrd", "print", rrd], capture_output=True, text=True)
    assert "Blueprint" in printed.stdout + printed.stderr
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
    options = ("--out", "--seed", "--user", "--task", "--mode", "--config", "--speed", "--json")
    for option in options:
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


def test_an_unknown_config_exits_2_naming_the_choices(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path / "o"), "--config", "best", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ours, paper or a JSON file" in err[0]


def test_a_config_file_trains_that_spotter(tmp_path):
    from spotting.errors import SpottingError
    from teleop.operator.demo import demo_spotter_config

    f = tmp_path / "cfg.json"
    f.write_text(json.dumps({"trainer": "fast", "epochs": 5, "min_active_k": 3}))
    cfg = demo_spotter_config(str(f), seed=4)
    assert (cfg.epochs, cfg.min_active_k, cfg.seed) == (5, 3, 4)
    f.write_text('{"epochs": "many"}')
    with pytest.raises(SpottingError, match=r"cfg.json: SpotterConfig.epochs must be an integer"):
        demo_spotter_config(str(f), seed=4)
    for text, why in [
        ("[" * 100_000, "nested too deeply"),
        ('{"epochs": ' + "9" * 4400 + "}", r"beyond ±2\*\*63"),
        ('{"alpha": NaN}', "NaN is not a JSON number"),
    ]:
        f.write_text(text)
        with pytest.raises(SpottingError, match=rf"cfg\.json: not a readable JSON file .*{why}"):
            demo_spotter_config(str(f), seed=4)


def test_an_out_that_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["demo", "--out", str(f), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a folder" in err[0]


def test_demo_enroll_uses_the_given_population_model_and_k_demonstrations(tmp_path, capsys):
    from spotting.config import SpotterConfig
    from spotting.experiments.paper_tests import PAPER_GESTURES
    from spotting.training.population import simulate_population, train_population

    sessions = simulate_population(PAPER_GESTURES, n_users=2, demos=2, seed=5)
    pop = train_population(
        sessions, SpotterConfig.ours(epochs=40, random_shapes=200), PAPER_GESTURES
    )
    path = pop.save(tmp_path / "pop.npz")
    before = path.read_bytes()
    out = tmp_path / "out"
    argv = ["demo", "--out", str(out), "--task", "poses", "--enroll", "1", "--population"]
    rc = main([*argv, str(path), "--quiet"])
    assert rc in (0, 1)  # a 2-user, 40-epoch population may or may not do the task
    doc = json.loads((out / "summary.json").read_text())
    assert doc["enroll_k"] == 1 and doc["spotter_trained"]
    from spotting.spotter import Spotter

    enrolled = Spotter.load(out / "spotter.npz")
    assert enrolled.meta["enrolled"]["k"] == 1 and enrolled.meta["demo"]["enroll_k"] == 1
    assert path.read_bytes() == before  # loaded, not rebuilt


@pytest.mark.slow  # builds the population model (~15 s of CPU) and runs the demo
def test_demo_enroll_1_does_the_pick_place_task(tmp_path):
    out = tmp_path / "out"
    argv = ["demo", "--out", str(out), "--task", "pick-place", "--enroll", "1", "--seed", "1"]
    assert main([*argv, "--quiet"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert doc["task_success"] and (out / "population.npz").is_file()


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_a_signal_during_the_session_brakes_and_keeps_summary_and_recording(
    tmp_path, name, monkeypatch, capsys
):
    import os
    import signal

    from teleop.operator import demo as demo_lib

    real = demo_lib.run_demo

    def run_demo(*a, progress, **k):
        def tick(sim_s):
            progress(sim_s)
            if sim_s >= 5.0:  # the signal, 5 s into the session
                os.kill(os.getpid(), getattr(signal, name))

        return real(*a, progress=tick, **k)

    monkeypatch.setattr(demo_lib, "run_demo", run_demo)
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out), "--task", "poses"]) == 1
    assert f"stopped by {name} after" in capsys.readouterr().err
    doc = json.loads((out / "summary.json").read_text())
    assert doc["ended_by"] == name.lower() and not doc["task_success"]
    assert 5.0 <= doc["sim_s"] < 7.0  # braked at once (the poses task takes 27 s)
    assert (out / "demo.rrd").is_file() and not (out / "demo.rrd.partial").exists()


def test_a_real_sigterm_keeps_summary_and_recording(tmp_path):
    """The signal from outside: in the session or just before it, both keep their outputs."""
    import os
    import signal
    import time

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "d"
    with open(tmp_path / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [sys.executable, "-m", "teleop.cli.main", "demo", "--out", str(out), "--task", "poses"],
            cwd=root,
            env={**os.environ, "PYTHONPATH": str(root)},
            stdout=subprocess.PIPE,
            stderr=err,
            text=True,
        )
        try:
            deadline = time.monotonic() + 300  # generous: a loaded machine trains slowly
            while not (out / "demo.rrd.partial").exists():  # the recording is open
                assert proc.poll() is None, (tmp_path / "stderr.txt").read_text()
                assert time.monotonic() < deadline, "the session did not start"
                time.sleep(0.02)
            proc.send_signal(signal.SIGTERM)
            stdout, _ = proc.communicate(timeout=300)
        finally:
            proc.kill()
    assert proc.returncode == 1, stdout
    assert "stopped by SIGTERM" in (tmp_path / "stderr.txt").read_text()
    doc = json.loads((out / "summary.json").read_text())
    assert doc["ended_by"] == "sigterm" and not doc["task_success"]
    assert (out / "demo.rrd").is_file() and not (out / "demo.rrd.partial").exists()


def test_a_second_demo_on_the_same_out_exits_2_at_once_naming_the_first(tmp_path, capsys):
    with folder_lock(tmp_path, "demo"):  # as a first demo holds it
        assert main(["demo", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path} is in use by another demo (pid {os.getpid()})" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [".lock"]  # nothing else written


def test_the_out_lock_goes_with_its_process_even_killed(tmp_path):
    code = (
        "import sys, time; from pathlib import Path; from teleop.cli.common import folder_lock\n"
        "with folder_lock(Path(sys.argv[1]), 'demo'):\n"
        "    print('held', flush=True); time.sleep(60)\n"
    )
    root = Path(__file__).resolve().parents[2]
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(tmp_path)],
        stdout=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(root)},
    )
    try:
        assert proc.stdout.readline() == b"held\n"
        with pytest.raises(UsageError, match=rf"in use by another demo \(pid {proc.pid}\)"):
            with folder_lock(tmp_path, "demo"):
                pass
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        with folder_lock(tmp_path, "demo"):  # free again
            pass
    finally:
        proc.kill()
        proc.wait()


SIX = Path(__file__).resolve().parents[2] / "docs" / "examples" / "six-gestures"


def test_the_help_names_the_gesture_set_options(capsys):
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    text = capsys.readouterr().out
    assert "--handshapes" in text and "--command-map" in text


@pytest.mark.parametrize(
    ("extra", "why"),
    [
        (["--handshapes", "/no/such.json"], "hand-shape library /no/such.json: cannot read"),
        (["--command-map", str(SIX / "command_map.json")], "not in the hand-shape library"),
        (
            ["--handshapes", str(SIX / "handshapes.json")],  # with Table I: no G1..G10 there
            "gesture(s) G1, G2, G3, G4, G5, G6, G7, G8, G9, G10 are not in the hand-shape library",
        ),
        (
            ["--handshapes", str(SIX / "handshapes.json"), "--enroll", "1"],
            "--enroll: the population spotter is of Table I's gestures",
        ),
    ],
)
def test_a_gesture_set_that_cannot_work_exits_2_before_training(tmp_path, capsys, extra, why):
    assert main(["demo", "--out", str(tmp_path / "o"), "--quiet", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and why in err[0], err
    assert not (tmp_path / "o" / "spotter.npz").exists()


def test_a_command_map_without_the_tasks_commands_exits_2_before_training(tmp_path, capsys):
    doc = json.loads((SIX / "command_map.json").read_text())
    doc["gestures"]["hook"] = "NONE"  # no vacuum: pick-place cannot be done, poses can
    f = tmp_path / "no_vacuum.json"
    f.write_text(json.dumps(doc))
    argv = ["demo", "--out", str(tmp_path / "o"), "--quiet", "--task", "pick-place"]
    argv += ["--handshapes", str(SIX / "handshapes.json"), "--command-map", str(f)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "has no gesture for VACUUM_ON, VACUUM_OFF, which task 'pick-place' needs" in err
