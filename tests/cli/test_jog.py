"""``glove-teleop jog``: runs a script, writes the issue's JSON and a Rerun file, rejects bad
input."""

from __future__ import annotations

import json

import pytest

from teleop.cli.main import main


def test_jog_writes_samples_and_summary_as_the_issue_gives(tmp_path, capsys):
    out = tmp_path / "jog.json"
    rc = main(
        [
            "jog",
            "--commands",
            "X+ 0.6; STOP 0.5; VACUUM_ON 0; RZ+ 0.2",
            "--json",
            str(out),
            "--quiet",
        ]
    )
    assert rc == 0
    doc = json.loads(out.read_text())
    samples = doc["samples"]
    assert len(samples) == 130  # 1.3 s at 100 Hz
    s0 = samples[0]
    assert set(s0) == {"t", "command", "status", "tcp_pos", "tcp_quat", "q", "attached"}
    assert s0["t"] == pytest.approx(0.01) and s0["command"] == "X+" and s0["attached"] is None
    assert len(s0["tcp_pos"]) == 3 and len(s0["tcp_quat"]) == 4 and len(s0["q"]) == 6
    assert samples[-1]["command"] == "RZ+"
    assert [s["status"] for s in samples].count("NOTHING_TO_GRIP") == 1
    summary = doc["summary"]
    for key in ("final_tcp_pos", "final_tcp_quat", "boxes", "max_tcp_speed_mps", "statuses_seen"):
        assert key in summary
    assert set(summary["boxes"]) == {"box_small", "box_medium", "box_large"}
    assert summary["statuses_seen"] == ["OK", "NOTHING_TO_GRIP"]
    assert summary["final_tcp_pos"][0] - samples[0]["tcp_pos"][0] == pytest.approx(0.06, rel=0.02)
    assert 0.09 < summary["max_tcp_speed_mps"] < 0.102
    assert "jog: 130 ticks" in capsys.readouterr().out
    lines = out.read_text().splitlines()  # compact: a line a tick, the summary a key a line
    assert len(lines) < 130 + 40  # indented, it was some 3 300 lines
    assert any(line.strip().startswith('"max_tcp_speed_mps": ') for line in lines)


def test_compact_json_reads_back_as_the_plain_dump():
    from teleop.cli.common import dumps_compact

    doc = {
        "samples": [{"t": 0.01, "q": [0.5, -1.0], "s": "OK", "a": None}] * 3,
        "summary": {"n": 3, "box": {"pos": [1.0, 2.0]}, "seen": ["OK"], "none": {}},
        "grid": [[1, 2], [3, 4]],
        "name": "caf\u00e9",
    }
    text = dumps_compact(doc)
    assert json.loads(text) == json.loads(json.dumps(doc))
    lines = text.splitlines()
    assert len(lines) == 20  # ticks and lists a line each; dicts outside lists indented
    assert lines[2] == '    {"t": 0.01, "q": [0.5, -1.0], "s": "OK", "a": null},'
    assert lines[8:11] == ['    "box": {', '      "pos": [1.0, 2.0]', "    },"]


def test_jog_latched_mode_and_speed(tmp_path):
    out = tmp_path / "j.json"
    assert (
        main(
            [
                "jog",
                "--commands",
                "Y- 0.1; NONE 1.0; STOP 0.4",
                "--mode",
                "latched",
                "--speed",
                "0.05",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    doc = json.loads(out.read_text())
    assert doc["summary"]["mode"] == "latched"
    assert doc["summary"]["max_tcp_speed_mps"] == pytest.approx(0.05, rel=0.03)


def test_jog_writes_a_rerun_recording(tmp_path):
    from teleop.recording import read_rrd

    rrd = tmp_path / "jog.rrd"
    assert main(["jog", "--commands", "Z+ 0.3; STOP 0.3", "--rrd", str(rrd), "--quiet"]) == 0
    data = read_rrd(rrd)
    assert any(k.startswith("world/tcp") for k in data)
    assert any("command" in k for k in data) and any("status" in k for k in data)


def test_jog_interrupted_keeps_the_recording_so_far(tmp_path, monkeypatch, capsys):
    import teleop.control.script_runner as runner
    from teleop.recording import read_rrd

    real = runner.run_script

    def run_script(entries, *, on_tick, **k):
        def tick(i, n):
            on_tick(i, n)
            if i == 30:  # Ctrl-C 0.3 s into the script
                raise KeyboardInterrupt

        return real(entries, on_tick=tick, **k)

    monkeypatch.setattr(runner, "run_script", run_script)
    rrd = tmp_path / "jog.rrd"
    assert main(["jog", "--commands", "Z+ 1; STOP 0.3", "--rrd", str(rrd), "--quiet"]) == 130
    assert "interrupted" in capsys.readouterr().err
    data = read_rrd(rrd)  # published, not deleted (it was, before)
    tcp = next(v for k, v in data.items() if k.startswith("world/tcp"))
    assert 20 <= len(tcp["sim_time"]) <= 31 and not (tmp_path / "jog.rrd.partial").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--commands", "X+ 1; FLY 2"], "command script entry 2 ('FLY 2'): unknown command 'FLY'"),
        (["--commands", "X+"], "expected 'COMMAND SECONDS'"),
        (
            ["--commands", "X+ 1", "--json", "/nonexistent/dir/x.json"],
            "folder /nonexistent/dir does not exist",
        ),
        (["--commands", "X+ 1", "--rrd", "/nonexistent/dir/x.rrd"], "does not exist"),
        (["--commands", "X+ 700"], "more than the 600 s accepted"),
    ],
)
def test_bad_input_is_one_line_on_stderr_with_status_2(argv, message, capsys, tmp_path):
    rc = main(["jog", *argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err
    assert err.count("\n") == 1
    assert not list(tmp_path.iterdir())


def test_speed_above_the_iso_limit_is_a_usage_error(capsys):
    # the limit is JogConfig's: the command line passes the speed on and reports its error
    assert main(["jog", "--commands", "X+ 1", "--speed", "0.3"]) == 2
    err = capsys.readouterr().err
    assert "0 < speed <= 0.25 m/s" in err and err.count("\n") == 1


def test_angular_speed_and_mode_are_checked_too(capsys):
    assert main(["jog", "--commands", "X+ 1", "--angular-speed", "3"]) == 2
    assert "JogConfig.angular_speed_rps: expected at most 2 rad/s" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["jog", "--commands", "X+ 1", "--mode", "sticky"])
    assert exc.value.code == 2
    assert "argument --mode: expected one of hold, latched, got 'sticky'" in capsys.readouterr().err
