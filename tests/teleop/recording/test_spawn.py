"""``--spawn`` starts the viewer on 127.0.0.1 only (Rerun's own spawn listens on every interface);
a fake viewer stands in for the real one, which needs a display."""

from __future__ import annotations

import socket
import sys
import textwrap

import pytest

from teleop.recording.errors import RecorderError
from teleop.recording.sinks import SPAWN_HOST, spawn_viewer

FAKE_VIEWER = textwrap.dedent(
    """
    import socket, sys, time
    args = sys.argv[1:]
    open(sys.argv[0] + ".args", "w").write(" ".join(args))
    host, port = args[args.index("--bind") + 1], int(args[args.index("--port") + 1])
    s = socket.socket(); s.bind((host, port)); s.listen()
    time.sleep(60)
    """
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_spawned_viewer_listens_on_loopback_only(tmp_path):
    fake = tmp_path / "viewer.py"
    fake.write_text(FAKE_VIEWER)
    port = _free_port()
    proc = spawn_viewer(port, rerun_argv=[sys.executable, str(fake)])
    try:
        assert proc is not None and proc.poll() is None
        args = (tmp_path / "viewer.py.args").read_text().split()
        assert args[args.index("--bind") + 1] == SPAWN_HOST == "127.0.0.1"
        assert args[args.index("--port") + 1] == str(port) and "--expect-data-soon" in args
        # a second spawn finds it listening and reuses it
        assert spawn_viewer(port, rerun_argv=[sys.executable, str(fake)]) is None
    finally:
        if proc is not None:
            proc.kill()
            proc.wait(10)


def test_a_viewer_that_exits_at_once_is_a_clear_error(tmp_path):
    with pytest.raises(RecorderError, match="exited \\(status 3\\) before listening"):
        spawn_viewer(_free_port(), rerun_argv=[sys.executable, "-c", "raise SystemExit(3)"])


def test_a_viewer_that_cannot_start_is_a_clear_error(tmp_path):
    with pytest.raises(RecorderError, match="cannot start the Rerun viewer"):
        spawn_viewer(_free_port(), rerun_argv=[str(tmp_path / "no-such-rerun")])
