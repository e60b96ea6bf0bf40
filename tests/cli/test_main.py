"""The command line as a whole: subcommands, exit status, one-line usage errors."""

import importlib
import importlib.metadata
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import teleop.cli
from teleop.cli.main import SUBCOMMANDS, build_parser, main

cli_main = importlib.import_module(
    "teleop.cli.main"
)  # the module (teleop.cli.main is the function)

REPO = Path(__file__).resolve().parents[2]


def test_every_subcommand_has_help_and_exits_0(capsys):
    names = build_parser()._subparsers._group_actions[0].choices
    assert list(names) == list(SUBCOMMANDS)
    assert {"simulate", "info", "record", "train", "evaluate", "reproduce", "jog", "bench"} <= set(
        names
    )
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
            "glove-teleop: error: the following arguments are required: COMMAND "
            "(see glove-teleop --help)",
        ),
        (["fly"], "glove-teleop: error: argument COMMAND: invalid choice: 'fly'"),
        (
            ["reproduce", "--reps", "0"],
            "glove-teleop reproduce: error: argument --reps: expected a positive integer, got '0'",
        ),
        (
            ["record", "--port", "/dev/null", "--out", "x.npz", "--timeout", "-1"],
            "glove-teleop record: error: argument --timeout: "
            "expected a positive number of seconds, got '-1'",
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


def test_version_is_the_installed_distributions(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    version = importlib.metadata.version("glove-teleop")
    assert capsys.readouterr().out == f"glove-teleop {version}\n"


def test_help_lists_every_subcommand_in_order_with_its_help_line(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--version" in out
    listing = out[out.index("COMMAND\n") :]
    positions = [listing.index(f"    {name} ") for name in SUBCOMMANDS]
    assert positions == sorted(positions)
    flat = " ".join(listing.split())
    for name in SUBCOMMANDS:
        help_line = " ".join(importlib.import_module(f"teleop.cli.{name}").HELP.split())
        assert f"{name} {help_line}" in flat


def test_every_subcommand_module_is_listed():
    helpers = {"common", "live", "main", "__main__"}  # shared modules, not subcommands
    modules = {m.name for m in pkgutil.iter_modules(teleop.cli.__path__)} - helpers
    assert modules == set(SUBCOMMANDS)


def test_a_listed_subcommand_without_a_module_is_an_error_not_a_skip(monkeypatch):
    monkeypatch.setattr(cli_main, "SUBCOMMANDS", (*SUBCOMMANDS, "no_such_subcommand"))
    with pytest.raises(ModuleNotFoundError, match="teleop.cli.no_such_subcommand"):
        build_parser()


def test_scripts_bench_is_the_bench_subcommand():
    env = {"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}
    script = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "bench.py"), "--help"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert script.returncode == 0, script.stderr
    sub = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from teleop.cli.main import main; sys.exit(main(['bench', '--help']))",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert script.stdout == sub.stdout and "usage: glove-teleop bench" in script.stdout


def test_python_dash_m_teleop_cli_is_the_console_script():
    import subprocess
    import sys

    for module in ("teleop.cli", "teleop.cli.main"):
        out = subprocess.run(
            [sys.executable, "-m", module, "--version"], capture_output=True, text=True, timeout=60
        )
        assert out.returncode == 0 and out.stdout.startswith("glove-teleop ")
        assert out.stderr == ""  # no RuntimeWarning about a module imported twice
