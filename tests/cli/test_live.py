"""Live viewing and video: ``--connect`` to a real Rerun server on loopback, ``--spawn`` and
``--viewer mujoco`` without a display, ``--video`` to an MP4 and without its extra."""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from teleop.cli.live import connect_url
from teleop.cli.main import main
from teleop.recording import read_rrd

ROOT = Path(__file__).resolve().parents[2]
RERUN = Path(sys.executable).with_name("rerun")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _rerun_server(saved: Path, env: dict[str, str]) -> tuple[int, subprocess.Popen]:
    """A Rerun gRPC server on loopback that saves what it receives to ``saved``, once listening."""
    port = _free_port()
    server = subprocess.Popen(
        [str(RERUN), "--bind", "127.0.0.1", "--port", str(port), "--save", str(saved)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        start_new_session=True,  # `rerun` is a wrapper: its binary must stop with it
    )
    deadline = time.monotonic() + 30
    while True:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return port, server
        if time.monotonic() > deadline:
            _stop_group(server)
            raise AssertionError("the rerun server never listened")
        time.sleep(0.2)


def _stop_group(proc: subprocess.Popen) -> None:
    """SIGTERM the session of ``proc`` (the rerun wrapper and its binary), SIGKILL what stays."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=20)
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=5)


def test_connect_addresses():
    assert connect_url("9877") == "rerun+http://127.0.0.1:9877/proxy"
    assert connect_url("viewer.local:9000") == "rerun+http://viewer.local:9000/proxy"
    url = "rerun+http://127.0.0.1:9876/proxy"
    assert connect_url(url) == url
    for bad in ("nope", "host:99999", "a/b:1"):
        with pytest.raises(argparse.ArgumentTypeError, match="expected rerun"):
            connect_url(bad)


@pytest.mark.parametrize("sub", ["jog", "run", "demo"])
@pytest.mark.parametrize("flag", [["--spawn"], ["--viewer", "mujoco"]])
def test_windows_without_a_display_fail_with_one_line(sub, flag, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if sub == "jog":
        argv = ["jog", "--commands", "X+ 0.2", *flag, "--rrd", str(tmp_path / "x.rrd")]
    elif sub == "demo":  # before any training or output folder
        argv = ["demo", "--out", str(tmp_path / "out"), *flag]
    else:
        model = tmp_path / "m.npz"
        model.write_bytes(b"")  # never read: the display is checked first
        argv = ["run", "--glove", "sim", "--model", str(model), *flag]
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert f"{' '.join(flag)}: no display (DISPLAY and WAYLAND_DISPLAY are unset)" in err
    assert [p.name for p in tmp_path.iterdir()] == (["m.npz"] if sub == "run" else [])


def test_jog_connect_streams_the_session_and_its_blueprint_to_a_rerun_server(tmp_path):
    saved = tmp_path / "received.rrd"
    env = dict(os.environ, RERUN_ANALYTICS="false")
    port, server = _rerun_server(saved, env)
    try:
        out = tmp_path / "jog.json"
        rc = main(
            [
                "jog",
                "--commands",
                "Z- 0.5; VACUUM_ON 0; STOP 0.1",
                "--connect",
                str(port),
                "--json",
                str(out),
            ]
        )
        assert rc == 0
        time.sleep(1.0)
    finally:
        _stop_group(server)
    data = read_rrd(saved)
    ticks = len(json.loads(out.read_text())["samples"])
    assert data["world/tcp"]["Transform3D:translation"].shape[0] == ticks
    assert [r[0] for r in data["teleop/status"]["TextLog:text"]] == ["OK", "NOTHING_TO_GRIP", "OK"]
    printed = subprocess.run(
        [str(RERUN), "rrd", "print", str(saved)], capture_output=True, text=True, env=env
    )
    assert "Blueprint" in printed.stdout + printed.stderr


@pytest.mark.slow  # needs the [video] extra, which `make test-slow` installs
def test_jog_video_writes_an_mp4_at_30_fps(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    video = tmp_path / "jog.mp4"
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "osmesa"), PYTHONPATH=str(ROOT))
    env.pop("DISPLAY", None)
    js = tmp_path / "jog.json"
    cmd = [sys.executable, "-m", "teleop.cli.main", "jog", "--commands", "Z- 0.3; STOP 0.1"]
    proc = subprocess.run(
        [*cmd, "--video", str(video), "--json", str(js)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    import imageio_ffmpeg

    frames, secs = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert frames == 13  # frame times 0, 1/30, ..., 0.4 s
    assert secs == pytest.approx(13 / 30, abs=0.05)
    assert json.loads(js.read_text())["summary"]["video"]["frames"] == 13
    assert [p.name for p in tmp_path.iterdir() if "partial" in p.name] == []


def test_video_without_its_extra_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails as if not installed
    rc = main(["jog", "--commands", "X+ 0.1", "--video", str(tmp_path / "v.mp4")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "needs the optional extra 'video'" in err and "glove-teleop[video]" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_demo_connect_streams_the_whole_task_to_a_rerun_server(tmp_path):
    """The demo through --connect: the server receives what demo.rrd holds, with its blueprint."""
    saved = tmp_path / "received.rrd"
    env = dict(os.environ, RERUN_ANALYTICS="false")
    port, server = _rerun_server(saved, env)
    try:
        out = tmp_path / "demo"
        argv = ["demo", "--out", str(out), "--task", "poses", "--connect", str(port), "--quiet"]
        assert main(argv) == 0
        time.sleep(1.0)
    finally:
        _stop_group(server)
    streamed, written = read_rrd(saved), read_rrd(out / "demo.rrd")
    n = written["world/tcp"]["Transform3D:translation"].shape[0]
    assert n > 1000 and streamed["world/tcp"]["Transform3D:translation"].shape[0] == n
    printed = subprocess.run(
        [str(RERUN), "rrd", "print", str(saved)], capture_output=True, text=True, env=env
    )
    assert "Blueprint" in printed.stdout + printed.stderr


# ------------------------------------------------------------------------------------------------
# The printed viewing hint (demo's last line): commands that run as printed


def _fake_env(root: Path, *, with_rerun: bool = True) -> Path:
    """``root/.venv/bin/python`` (and an executable ``rerun`` beside it)."""
    bindir = root / ".venv" / "bin"
    bindir.mkdir(parents=True)
    (bindir / "python").write_text("")
    if with_rerun:
        (bindir / "rerun").write_text("#!/bin/sh\n")
        (bindir / "rerun").chmod(0o755)
    return bindir / "python"


def test_the_hint_names_the_rerun_beside_the_interpreter_relative_to_the_cwd(tmp_path):
    from teleop.cli.live import rerun_command, viewing_hint

    python = _fake_env(tmp_path)
    assert rerun_command(str(python), cwd=tmp_path) == ".venv/bin/rerun"
    hint = viewing_hint("out/demo.rrd", display=True, executable=str(python), cwd=tmp_path)
    assert hint == "open the recording with: .venv/bin/rerun --bind 127.0.0.1 out/demo.rrd"
    # outside the cwd: the absolute path; in the bin folder itself: ./rerun, not a PATH lookup
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    assert rerun_command(str(python), cwd=elsewhere) == str(python.with_name("rerun"))
    assert rerun_command(str(python), cwd=python.parent) == "./rerun"


def test_without_a_display_the_hint_adds_the_web_viewer(tmp_path):
    from teleop.cli.live import viewing_hint

    python = _fake_env(tmp_path)
    hint = viewing_hint("out/demo.rrd", display=False, executable=str(python), cwd=tmp_path)
    assert hint.startswith(
        "open the recording with: .venv/bin/rerun --bind 127.0.0.1 out/demo.rrd; "
    )
    assert ".venv/bin/rerun --web-viewer --bind 127.0.0.1 out/demo.rrd" in hint


def test_without_a_rerun_beside_the_interpreter_the_hint_runs_the_module(tmp_path):
    from teleop.cli.live import rerun_command, viewing_hint

    python = _fake_env(tmp_path / "my env", with_rerun=False)
    assert rerun_command(str(python), cwd=tmp_path) == "'my env/.venv/bin/python' -m rerun"
    hint = viewing_hint(tmp_path / "a b.rrd", display=True, executable=str(python), cwd=tmp_path)
    assert hint == (
        "open the recording with: 'my env/.venv/bin/python' -m rerun --bind 127.0.0.1 'a b.rrd'"
    )


def test_the_hinted_command_runs_as_printed_without_the_venv_on_path(tmp_path):
    import shlex

    from teleop.cli.live import rerun_command, viewing_hint

    env = {**os.environ, "PATH": "/usr/bin:/bin"}  # no venv bin: a bare `rerun` is not found
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    argv = shlex.split(rerun_command())
    done = subprocess.run([*argv, "--version"], capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 0 and "rerun" in done.stdout, done.stderr
    # the web viewer's flag is one the viewer knows
    helped = subprocess.run([*argv, "--help"], capture_output=True, text=True, env=env, timeout=60)
    assert "--web-viewer" in helped.stdout and "--bind" in helped.stdout
    assert "--web-viewer --bind 127.0.0.1" in viewing_hint("x.rrd", display=False)


# ------------------------------------------------------------------------------------------------
# --viewer mujoco: the window opens on the model's overview camera (tested on a fake handle: the
# real one needs a display)


class _FakeHandle:
    def __init__(self) -> None:
        import mujoco

        self.cam = mujoco.MjvCamera()
        self.locked = 0

    def lock(self):
        import contextlib

        handle = self

        @contextlib.contextmanager
        def held():
            handle.locked += 1
            yield
            handle.locked -= 1

        return held()


def test_the_mujoco_window_looks_through_the_overview_camera():
    import mujoco

    from teleop.cli.live import use_model_camera
    from teleop.sim.cell import Cell

    cell = Cell()
    handle = _FakeHandle()
    assert handle.cam.type == mujoco.mjtCamera.mjCAMERA_FREE
    assert use_model_camera(handle, cell.model)
    assert handle.cam.type == mujoco.mjtCamera.mjCAMERA_FIXED
    overview = mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_CAMERA, "overview")
    assert overview >= 0 and handle.cam.fixedcamid == overview
    assert handle.locked == 0


def test_a_model_without_that_camera_keeps_the_free_camera():
    import mujoco

    from teleop.cli.live import use_model_camera

    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><camera name="side" pos="1 0 0"/><geom size="0.1"/>'
        "</worldbody></mujoco>"
    )
    handle = _FakeHandle()
    assert not use_model_camera(handle, model)
    assert handle.cam.type == mujoco.mjtCamera.mjCAMERA_FREE
    assert use_model_camera(handle, model, "side")
    assert handle.cam.fixedcamid == 0


# ------------------------------------------------------------------------------------------------
# --serve: Rerun's web viewer on 127.0.0.1 only, while the session runs


def _listeners(port: int) -> list[str]:
    """The local addresses (hex, as /proc/net/tcp{,6} write them) listening on ``port``."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            next(f)
            for line in f:
                fields = line.split()
                addr, hexport = fields[1].rsplit(":", 1)
                if int(hexport, 16) == port and fields[3] == "0A":  # 0A: LISTEN
                    found.append(addr)
    return found


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads /proc/net/tcp")
def test_serve_listens_on_loopback_only_while_the_session_runs(tmp_path, monkeypatch, capsys):
    import urllib.parse
    import urllib.request

    from teleop.cli import live

    web = _free_port()
    seen: dict[str, object] = {}
    print_served = live._print_served

    def served(url: str) -> None:  # called once both servers listen, before the session
        parts = urllib.parse.urlsplit(url)
        grpc = urllib.parse.urlsplit(urllib.parse.parse_qs(parts.query)["url"][0])
        seen["url"], seen["grpc"] = url, grpc.port
        seen["web_listeners"], seen["grpc_listeners"] = _listeners(web), _listeners(grpc.port)
        with urllib.request.urlopen(url, timeout=30) as page:  # the viewer's page is served
            seen["status"] = page.status
        print_served(url)

    monkeypatch.setattr(live, "_print_served", served)
    rrd = tmp_path / "jog.rrd"
    argv = ["jog", "--commands", "X+ 0.3; STOP 0.1", "--serve", str(web), "--rrd", str(rrd)]
    assert main(argv) == 0
    url = seen["url"]
    assert isinstance(url, str) and url.startswith(f"http://127.0.0.1:{web}/?url=rerun%2Bhttp")
    assert seen["status"] == 200
    assert seen["web_listeners"] == ["0100007F"]  # 127.0.0.1, no 0.0.0.0 or ::
    assert seen["grpc_listeners"] == ["0100007F"]
    assert f"serving the session to a browser: open {url}" in capsys.readouterr().err
    # the session ended cleanly: the file is complete, and the servers are gone
    assert read_rrd(rrd)["world/tcp"]["Transform3D:translation"].shape[0] == 40
    assert _listeners(web) == [] and _listeners(int(seen["grpc"])) == []  # type: ignore[arg-type]


def test_serve_on_a_port_in_use_fails_with_one_line(tmp_path, capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        rrd = tmp_path / "x.rrd"
        rc = main(["jog", "--commands", "X+ 0.1", "--serve", str(port), "--rrd", str(rrd)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert f"--serve: 127.0.0.1:{port} is in use" in err and "--serve PORT" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", ["0", "70000", "x"])
def test_serve_wants_a_port_number(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["jog", "--commands", "X+ 0.1", "--serve", bad])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "--serve: expected a port number 1-65535" in err
