"""``glove-teleop run``, in-process: replay, simulated and serial (emulated) gloves, JSON, Rerun,
errors."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

from glove.cyberglove.emulator import CyberGloveEmulator, default_raw
from glove.sim.scripts import scripted, training_demonstrations
from glove.sim.simulated import population, simulate_session
from spotting.config import SpotterConfig
from spotting.training.pipeline import train_spotter
from teleop.cli.common import UsageError
from teleop.cli.main import main
from teleop.cli.run import DEFAULT_GESTURES, parse_gestures
from teleop.recording import read_rrd


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A spotter trained on G1 and G2 of simulated user 1, and a replay: rest, G2 + button, G1,
    rest."""
    d = tmp_path_factory.mktemp("run")
    user = population([1], seed=0)[0]
    demos = simulate_session(
        training_demonstrations(("G1", "G2"), reps=6, rng=np.random.default_rng(1)), user, seed=1
    )
    spotter, _ = train_spotter([demos], SpotterConfig.ours(epochs=100))
    model = spotter.save(d / "model.npz")
    rec = simulate_session(
        scripted([(None, False, 0.5), ("G2", True, 0.3), ("G1", True, 1.2), (None, False, 0.5)]),
        user,
        seed=5,
    )
    replay = rec.save(d / "replay.npz")
    return {"model": model, "replay": replay, "n": len(rec)}


def _one_line_error(capsys, rc, start):
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"glove-teleop run: error: {start}"), err
    return err


def test_a_replay_jogs_x_plus_then_stops_and_writes_json_and_a_rerun_file(files, tmp_path, capsys):
    out, rrd = tmp_path / "run.json", tmp_path / "run.rrd"
    rc = main(
        [
            "run",
            "--glove",
            f"replay:{files['replay']}",
            "--model",
            str(files["model"]),
            "--mode",
            "latched",
            "--json",
            str(out),
            "--rrd",
            str(rrd),
            "--quiet",
        ]
    )
    text = capsys.readouterr().out
    assert rc == 0
    assert text.startswith(f"run: {files['n']} samples") and "X+ 1" in text and "STOP 1" in text
    doc = json.loads(out.read_text())
    assert (
        doc["samples"] == files["n"]
        and doc["mode"] == "latched"
        and doc["command_map"] == "paper-table-1"
    )
    assert doc["command_runs"]["X+"] == 1 and doc["command_runs"]["STOP"] == 1
    assert [s["gesture"] for s in doc["spots"]][:2] == [None, "G2"]
    assert doc["final_tcp_pos"][0] > 0.64  # home is at x = 0.602 m
    assert (
        doc["statuses_seen"] == ["OK"]
        and doc["attached"] is None
        and set(doc["boxes"]) >= {"box_small"}
    )

    data = read_rrd(rrd)
    for entity in (
        "glove/angles_deg",
        "glove/button",
        "spotting/net1",
        "spotting/gesture",
        "spotting/fresh",
        "teleop/command",
        "teleop/status",
        "world/tcp",
        "plots/tcp_pos_m",
    ):
        assert entity in data, entity
    assert len(data["glove/angles_deg"]["sample"]) == files["n"]
    assert data["glove/angles_deg"]["Scalars:scalars"].shape[1] == 22
    commands = [row[0] for row in data["teleop/command"]["TextLog:text"]]
    assert "X+" in commands and "STOP" in commands and commands.index("X+") < commands.index("STOP")
    assert len(data["plots/tcp_pos_m"]["sim_time"]) == doc["ticks"]
    x = data["plots/tcp_pos_m"]["Scalars:scalars"][:, 0]
    assert x[-1] == pytest.approx(doc["final_tcp_pos"][0], abs=1e-9)


def test_the_default_simulated_operator_jogs_and_stops(files, capsys):
    assert main(["run", "--glove", "sim", "--model", str(files["model"]), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "X+" in text and "STOP" in text


def test_gestures_and_duration_on_the_simulated_glove(files, tmp_path, capsys):
    out = tmp_path / "r.json"
    rc = main(
        [
            "run",
            "--glove",
            "sim",
            "--model",
            str(files["model"]),
            "--gestures",
            "rest 0.5; G2 on 3",
            "--duration",
            "1.5",
            "--json",
            str(out),
            "--quiet",
            "--seed",
            "3",
            "--user",
            "2",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    doc = json.loads(out.read_text())
    assert doc["sim_s"] == pytest.approx(1.5) and doc["samples"] == 100


def test_a_serial_glove_runs_at_its_pace_until_the_duration(files, capsys):
    with CyberGloveEmulator(default_raw(300)) as emu:
        rc = main(
            [
                "run",
                "--glove",
                f"serial:{emu.port}",
                "--model",
                str(files["model"]),
                "--duration",
                "1.0",
                "--quiet",
            ]
        )
    assert rc == 0, capsys.readouterr().err
    assert capsys.readouterr().out.startswith("run: 67 samples, 1.00 s simulated")


def test_a_serial_glove_lost_mid_session_fails_with_exit_1_and_keeps_its_results(
    files, tmp_path, capsys
):
    out, rrd = tmp_path / "lost.json", tmp_path / "lost.rrd"
    with CyberGloveEmulator(default_raw(300), silent_after=40) as emu:
        rc = main(
            [
                "run",
                "--glove",
                f"serial:{emu.port}",
                "--model",
                str(files["model"]),
                "--quiet",
                "--json",
                str(out),
                "--rrd",
                str(rrd),
            ]
        )
    err = capsys.readouterr().err
    assert rc == 1 and err.count("\n") == 1
    assert (
        err.startswith("glove-teleop run: failed:")
        and "the session stopped after 40 samples" in err
    )
    doc = json.loads(out.read_text())
    assert doc["ended_by"] in ("glove_timeout", "glove_lost") and doc["samples"] == 40
    assert doc["error"] and doc["halt"]["travel_m"] <= 0.005
    data = read_rrd(rrd)
    assert len(data["glove/angles_deg"]["sample"]) == 40
    statuses = data["teleop/status"]
    assert statuses, "the stop's statuses are recorded"


def test_sigterm_ends_a_serial_session_with_the_arm_stopped_and_every_output_written(
    files, tmp_path, capsys, monkeypatch
):
    import teleop.session.session as session_mod
    from teleop.session.rate_guard import GloveRateGuard

    # the unpaced emulator is a glove far faster than its period, which a live session refuses
    # after about 2.5 s of its clock (tests/teleop/test_watchdog.py); here it must stream on
    monkeypatch.setattr(session_mod, "GloveRateGuard", lambda: GloveRateGuard(slack_s=1e9))
    out, rrd = tmp_path / "term.json", tmp_path / "term.rrd"
    stop = threading.Event()

    def terminate_once_streaming(emu):
        while not stop.is_set() and emu.records_sent < 30:
            time.sleep(0.005)
        stop.wait(2.0)  # the session is running by then (the cell and the IK are built)
        if not stop.is_set():
            os.kill(os.getpid(), signal.SIGTERM)

    # not paced: under load a paced emulator's samples can come late enough to trip the 25 ms
    # watchdog first (see docs/safety.md)
    with CyberGloveEmulator(default_raw(1000), loop=True) as emu:
        thread = threading.Thread(target=terminate_once_streaming, args=(emu,))
        thread.start()
        try:
            rc = main(
                ["run", "--glove", f"serial:{emu.port}", "--model", str(files["model"])]
                + ["--quiet", "--json", str(out), "--rrd", str(rrd)]
            )
        finally:
            stop.set()
            thread.join()
    assert rc == 0, capsys.readouterr().err
    doc = json.loads(out.read_text())
    assert doc["ended_by"] == "sigterm" and doc["interrupted"] and doc["samples"] >= 25
    assert len(read_rrd(rrd)["glove/angles_deg"]["sample"]) == doc["samples"]


def test_a_missing_model_exits_2(files, tmp_path, capsys):
    rc = main(["run", "--glove", "sim", "--model", str(tmp_path / "none.npz")])
    _one_line_error(capsys, rc, f"{tmp_path / 'none.npz'}: no such model file")


def test_a_missing_replay_file_exits_2(files, tmp_path, capsys):
    rc = main(["run", "--glove", f"replay:{tmp_path / 'x.npz'}", "--model", str(files["model"])])
    _one_line_error(capsys, rc, f"--glove replay:{tmp_path / 'x.npz'}: no such file")


def test_a_serial_port_that_does_not_exist_exits_2(files, capsys):
    rc = main(["run", "--glove", "serial:/dev/no-such-glove", "--model", str(files["model"])])
    _one_line_error(capsys, rc, "cannot open serial port '/dev/no-such-glove'")


@pytest.mark.parametrize(
    ("glove", "extra", "msg"),
    [
        (
            "usb",
            [],
            "--glove usb: unknown kind; expected one of replay:FILE, serial:PORT, sim[:SCRIPT]",
        ),
        ("replay", [], "--glove replay: expected replay:FILE"),
        ("serial:", [], "--glove serial:: expected serial:PORT"),
        (
            "replay:x.npz",
            ["--script", "training"],
            "--script and --gestures are for --glove sim only",
        ),
        (
            "sim",
            ["--gestures", "G2 on"],
            "--gestures entry 1 ('G2 on'): expected a hold time in seconds, got 'on'",
        ),
        (
            "sim",
            ["--gestures", "G2 up 1"],
            "--gestures entry 1 ('G2 up 1'): expected the button state 'on' or 'off'",
        ),
        (
            "sim",
            ["--gestures", "G99 on 1"],
            "simulate_session: script 'run': unknown gesture(s) ['G99'] for hand-shape library "
            "'shipped'; expected one of G1..G30",
        ),
        ("sim", ["--gestures", "G2 on 1; a,b 1"], "script step: shape name 'A,B' is not a name"),
        ("sim", ["--script", "nope"], "unknown script 'nope'"),
    ],
)
def test_bad_glove_specs_exit_2_with_one_line(files, glove, extra, msg, capsys):
    rc = main(["run", "--glove", glove, "--model", str(files["model"]), *extra])
    _one_line_error(capsys, rc, msg)


def test_a_model_gesture_missing_from_the_command_map_is_named(files, tmp_path, capsys):
    cmap = tmp_path / "map.json"
    cmap.write_text(
        json.dumps(
            {
                "format": "glove-teleop-command-map",
                "version": 1,
                "name": "g1-only",
                "gestures": {"G1": "STOP"},
            }
        )
    )
    rc = main(["run", "--glove", "sim", "--model", str(files["model"]), "--command-map", str(cmap)])
    _one_line_error(capsys, rc, "command map 'g1-only' has no entry for gesture(s) 'G2'")


def test_a_missing_output_folder_exits_2_before_any_work(files, tmp_path, capsys):
    rc = main(
        [
            "run",
            "--glove",
            "sim",
            "--model",
            str(files["model"]),
            "--rrd",
            str(tmp_path / "no" / "r.rrd"),
        ]
    )
    _one_line_error(capsys, rc, f"--rrd {tmp_path / 'no' / 'r.rrd'}: folder")


def test_parse_gestures_reads_buttons_rests_and_seconds():
    assert parse_gestures("G2 on 1.5; G1 0.5s\nrest 1; g10 OFF 2") == [
        ("G2", True, 1.5),
        ("G1", False, 0.5),
        (None, False, 1.0),
        ("G10", False, 2.0),
    ]
    assert parse_gestures(DEFAULT_GESTURES)[1] == ("G2", True, 0.6)
    with pytest.raises(UsageError, match="expected at least one entry"):
        parse_gestures(" ; ")
    with pytest.raises(UsageError, match=r"entry 2 \('G1 -1'\): expected a hold time > 0 s"):
        parse_gestures("G2 1; G1 -1")


@pytest.mark.parametrize(
    ("raw", "msg"),
    [
        (b'{"name": "\xff"}', "command map {}: not UTF-8 text"),
        (b"[" * 50_000, "command map {}: JSON nested too deeply"),
    ],
)
def test_a_command_map_that_is_not_utf8_or_too_deep_exits_2_with_one_line(
    files, tmp_path, capsys, raw, msg
):
    cmap = tmp_path / "map.json"
    cmap.write_bytes(raw)
    rc = main(["run", "--glove", "sim", "--model", str(files["model"]), "--command-map", str(cmap)])
    _one_line_error(capsys, rc, msg.format(cmap))


@pytest.fixture(scope="module")
def gap_replay(files, tmp_path_factory):
    """X+ (G2 + button), STOP (G1) with 0.3 s of its samples cut out (a silent glove), X+ again."""
    from glove.io.recording import Recording

    user = population([1], seed=0)[0]
    rec = simulate_session(
        scripted([(None, False, 0.4), ("G2", True, 0.6), ("G1", True, 1.6), ("G2", True, 1.0)]),
        user,
        seed=7,
    )
    t = rec.t - rec.t[0]
    keep = ~((t > 1.25) & (t < 1.55))  # inside the G1 hold, after its first report
    cut = rec.select(np.flatnonzero(keep))
    assert isinstance(cut, Recording)
    return cut.save(tmp_path_factory.mktemp("gap") / "gap.npz")


@pytest.mark.parametrize("wait", [False, True], ids=["end", "wait"])
def test_on_glove_loss_wait_resumes_after_the_glove_and_a_held_stop(
    files, gap_replay, tmp_path, capsys, wait
):
    out = tmp_path / "r.json"
    argv = ["run", "--glove", f"replay:{gap_replay}", "--model", str(files["model"])]
    argv += ["--json", str(out), "--quiet"] + (["--on-glove-loss", "wait"] if wait else [])
    rc = main(argv)
    doc = json.loads(out.read_text())
    if not wait:  # as before: the silence ends the session
        assert rc == 1 and doc["ended_by"] == "glove_timeout" and doc["glove_losses"] == []
        return
    text = capsys.readouterr().out
    assert rc == 0 and doc["ended_by"] == "end", text
    (loss,) = doc["glove_losses"]
    assert loss["resumed_s"] is not None and loss["resumed_s"] - loss["stopped_s"] >= 0.5
    assert "the glove went silent 1 time(s), resumed 1" in text
    assert doc["command_runs"].get("X+", 0) >= 2  # X+ before the silence, and after the resume
