"""The docs' shell blocks marked ``docs-test: run`` run as written and print what the docs say.

Each block runs in a fresh folder, with this interpreter's ``bin`` first on ``PATH`` (so
``glove-teleop`` and ``python`` are the venv's), this checkout on ``PYTHONPATH`` and ``.venv`` in
the folder linked to the running environment (for blocks that say ``.venv/bin/python``, as a
reader in the repository does); the markers and their checks are described in
:mod:`tests.support.doc_blocks`.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from tests.support.doc_blocks import ROOT, Block, Marker, shell_blocks, transcript

RUN = [b for b in shell_blocks() if b.marker is not None and b.marker.action == "run"]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(ROOT)
    return env


def _shell(script: str, cwd: Path, timeout_s: float, where: str) -> str:
    """Standard output of ``script`` under ``bash -e -o pipefail``; fails the test on exit != 0."""
    proc = subprocess.Popen(
        ["bash", "-e", "-o", "pipefail", "-c", script],
        cwd=cwd,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: a timeout ends the commands it started
    )
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"{where}: still running after {timeout_s:g} s: {script!r}")
    assert proc.returncode == 0, (
        f"{where}: exit {proc.returncode} from {script!r}\nstderr:\n{err[-3000:]}"
    )
    return out


@contextmanager
def _served(marker: Marker, cwd: Path) -> Iterator[str]:
    """The port of the marker's ``serve`` command, running while the block does."""
    proc = subprocess.Popen(
        marker.serve.split(),
        cwd=cwd,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        assert proc.stdout is not None
        port = proc.stdout.readline().strip()
        assert port, f"{marker.serve!r} printed no port (exit {proc.poll()})"
        yield port
    finally:
        if proc.poll() is None:
            proc.terminate()
        proc.wait(timeout=10)


def _blank(text: str, ignores: tuple[str, ...]) -> str:
    for rx in ignores:
        text = re.sub(rx, "<varies>", text)
    return text


def _run(block: Block, cwd: Path, port: str) -> str:
    """Run the block; check a transcript's shown output; return all its standard output."""
    marker = block.marker
    assert marker is not None
    code = block.code.replace(marker.port, port) if marker.port else block.code
    if block.lang != "console":
        return _shell(code, cwd, marker.timeout_s, block.where)
    outputs = []
    for cmd in transcript(code):
        out = _shell(cmd.text, cwd, marker.timeout_s, block.where)
        outputs.append(out)
        if cmd.output:
            got = [_blank(line.rstrip(), marker.ignores) for line in out.splitlines()]
            shown = [_blank(line.rstrip(), marker.ignores) for line in cmd.output]
            assert got == shown, f"{block.where}: `{cmd.text}` printed other than the doc shows"
    return "".join(outputs)


@pytest.mark.slow  # every run block: about 2 minutes on 2 cores (tests/support/doc_blocks.py)
@pytest.mark.parametrize("block", RUN, ids=[b.where for b in RUN])
def test_the_shell_block_runs_and_prints_what_the_doc_states(block: Block, tmp_path: Path):
    marker = block.marker
    assert marker is not None
    (tmp_path / ".venv").symlink_to(sys.prefix, target_is_directory=True)
    if marker.serve:
        with _served(marker, tmp_path) as port:
            out = _run(block, tmp_path, port)
    else:
        out = _run(block, tmp_path, marker.port)
    for text in marker.expects:
        assert text in out, f"{block.where}: the output lacks {text!r}:\n{out[-3000:]}"
    for rx in marker.expect_res:
        assert re.search(rx, out), (
            f"{block.where}: the output does not match {rx!r}:\n{out[-3000:]}"
        )
