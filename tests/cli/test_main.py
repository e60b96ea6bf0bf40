"""The command line as a whole (DESIGN §6): subcommands, exit status, one-line usage errors."""

import subprocess
import sys
from pathlib import Path

import pytest

from teleop.cli.main import SUBCOMMANDS, build_parser, main


def test_every_built_subcommand_has_help_and_exits_0(capsys):
    names = build_parser()._subparsers._group_actions[0].choices
    assert {"simulate", "info", "record", "train", "evaluate", "reproduce", "jog", "bench"} <= set(
        names
    )
    assert set(names) <= set(SUBCOMMANDS)
    for name in names:
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0
        assert f"usage: glove-teleop {name}" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            [],
            "glove-teleop: error: the following arguments are required: COMMAND (see glove-teleop --help)",
        ),
        (["fly"], "glove-teleop: error: argument COMMAND: invalid choice: 'fly'"),
        (
            ["reproduce", "--reps", "0"],
            "glove-teleop reproduce: error: argument --reps: expected a positive integer, got '0'",
        ),
        (
            ["record", "--port", "/dev/null", "--out", "x.npz", "--timeout", "-1"],
            "glove-teleop record: error: argument --timeout: expected a positive number of seconds, got '-1'",
        ),
    ],
)
def test_a_usage_error_is_one_line_on_stderr_and_exit_2(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(message) and captured.err.count("\n") == 1
    assert captured.out == ""


def test_the_console_script_reports_bad_input_without_a_traceback(tmp_path):
    bad = tmp_path / "not-a-recording.npz"
    bad.write_text("hello")
    script = Path(sys.executable).with_name("glove-teleop")  # the installed console script
    out = subprocess.run([str(script), "info", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2
    assert (
        out.stderr.startswith(f"glove-teleop info: error: {bad}") and "Traceback" not in out.stderr
    )
    assert out.stderr.count("\n") == 1 and bad.read_text() == "hello"
