"""SIGINT, SIGTERM and SIGKILL during ``glove-teleop run --rrd --json`` and ``record``, as real
subprocesses against the realtime pty emulator: what each ending keeps."""

from __future__ import annotations

import functools
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from glove.cyberglove.emulator import CyberGloveEmulator, default_raw
from glove.io.recording import Recording
from teleop.recording import read_rrd
from teleop.recording.reader import rrd_problem
from tests.support.models import g1_g2_model

ROOT = Path(__file__).resolve().parents[2]
KILL_AT_RECORDS = 150  # 2.25 s of glove time: past two 1 s flushes of the .rrd
PERIOD_S = 0.015


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """A spotter trained on G1 and G2 of simulated user 1."""
    return g1_g2_model(tmp_path_factory.mktemp("sig") / "model.npz")


def _cli(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "teleop.cli.main", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        # a job started in the background ignores SIGINT; the CLI must see it as Ctrl-C does
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


class _StoppedBeforeTheSignal(Exception):
    """The session's watchdog stopped it before the test's signal came: its glove reader was
    starved on a loaded machine (the known limit in docs/safety.md, issue 18), not what these tests
    test. Seen in a clean-clone CI run: two cases stopped at 2.5 s, before their signal."""


def _retry_a_spurious_stop(test):
    """Run the test once more, in an emptied ``tmp_path``, if its session stopped on its own
    before the signal (:class:`_StoppedBeforeTheSignal`); a second such stop fails."""

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        try:
            return test(*args, **kwargs)
        except _StoppedBeforeTheSignal as exc:
            print(f"retried after a spurious stop: {exc}")
            tmp = kwargs["tmp_path"]
            for p in tmp.iterdir():
                shutil.rmtree(p) if p.is_dir() else p.unlink()
        try:
            return test(*args, **kwargs)
        except _StoppedBeforeTheSignal as exc:
            raise AssertionError(f"the session stopped before the signal twice: {exc}") from None

    return wrapper


def _running(proc: subprocess.Popen) -> None:
    """The CLI still runs; else fail with its stderr (or :class:`_StoppedBeforeTheSignal`)."""
    if proc.poll() is None:
        return
    err = proc.communicate()[1].decode()
    if "no glove sample for" in err:
        raise _StoppedBeforeTheSignal(err.strip().splitlines()[-1])
    raise AssertionError(err)


def _await_session(
    emu: CyberGloveEmulator, proc: subprocess.Popen, started: Path | None = None
) -> int:
    """Wait until the emulator has streamed KILL_AT_RECORDS; the records streamed then.

    ``started``: a session's ``.rrd.partial``; wait first for it to grow (the session has run and
    flushed a second of it), then for 75 records more, so that a loaded machine, slow to build the
    cell while the glove streams into the pty, never gets the signal before the session runs.
    """
    deadline = time.monotonic() + 60
    if started is not None:
        first = None
        while True:
            _running(proc)
            assert time.monotonic() < deadline, "the session never flushed its recording"
            size = started.stat().st_size if started.exists() else None
            if first is None:
                first = size
            elif size is not None and size > first:
                break
            time.sleep(0.01)
    target = max(KILL_AT_RECORDS, emu.records_sent + (75 if started is not None else 0))
    while emu.records_sent < target:
        _running(proc)
        assert time.monotonic() < deadline, "the CLI never read the glove"
        time.sleep(0.005)
    return emu.records_sent


def _signal_after(
    emu: CyberGloveEmulator, proc: subprocess.Popen, sig: int, started: Path | None = None
) -> int:
    """Send ``sig`` once the session runs (:func:`_await_session`); the records streamed then."""
    k = _await_session(emu, proc, started)
    proc.send_signal(sig)
    proc.wait(timeout=20)
    return k


SIGS = [("SIGINT", "interrupted"), ("SIGTERM", "sigterm"), ("SIGHUP", "sighup")]


@pytest.mark.parametrize("name,ended_by", SIGS, ids=[s for s, _ in SIGS])
@_retry_a_spurious_stop
def test_run_stopped_by_a_signal_writes_the_json_and_the_final_rrd(model, tmp_path, name, ended_by):
    j, r = tmp_path / "r.json", tmp_path / "r.rrd"
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli(
            "run",
            "--glove",
            f"serial:{emu.port}",
            "--model",
            str(model),
            "--rrd",
            str(r),
            "--json",
            str(j),
            "--quiet",
        )
        k = _signal_after(emu, proc, getattr(signal, name), started=Path(f"{r}.partial"))
    err = proc.stderr.read().decode()
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    doc = json.loads(j.read_text())
    assert doc["ended_by"] == ended_by and doc["halt"]["travel_m"] <= 0.005
    assert k - 5 <= doc["samples"] <= k + 5
    assert r.is_file() and not Path(f"{r}.partial").exists()
    glove = read_rrd(r)["glove/angles_deg"]
    # every sample counted is in the final .rrd; the signal may land between the logging of a
    # sample and its count (KeyboardInterrupt comes between any two bytecodes), so the .rrd can
    # hold that one sample more (seen once in make test under load: 150 rows, 149 counted)
    assert doc["samples"] <= len(glove["sample"]) <= doc["samples"] + 1
    print(f"{name} after {k} records: {doc['samples']} samples in the json and the .rrd")


@_retry_a_spurious_stop
def test_run_killed_keeps_the_rrd_partial_readable_up_to_its_last_second(model, tmp_path):
    j, r = tmp_path / "r.json", tmp_path / "r.rrd"
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli(
            "run",
            "--glove",
            f"serial:{emu.port}",
            "--model",
            str(model),
            "--rrd",
            str(r),
            "--json",
            str(j),
            "--quiet",
        )
        k = _signal_after(emu, proc, signal.SIGKILL, started=Path(f"{r}.partial"))
    assert proc.returncode == -signal.SIGKILL
    assert not j.exists() and not r.exists()  # nothing runs after SIGKILL
    kept = read_rrd(Path(f"{r}.partial"))
    samples = kept["glove/angles_deg"]["sample"]
    np.testing.assert_array_equal(samples, np.arange(len(samples)))  # a prefix, none missing
    t_kept = float(kept["glove/angles_deg"]["sim_time"][-1])
    t_kill = (k - 1) * PERIOD_S  # the last sample the glove had sent
    print(f"SIGKILL at {t_kill:.3f} s of glove time: the .rrd.partial holds up to {t_kept:.3f} s")
    assert t_kill - t_kept <= 1.0 + 0.1, (t_kill, t_kept)  # at most the last second (+ backlog)
    assert float(kept["plots/tcp_pos_m"]["sim_time"][-1]) >= t_kept - 1.0


@pytest.mark.parametrize(
    "name,stopped_by", [("SIGINT", "interrupt"), ("SIGTERM", "sigterm"), ("SIGHUP", "sighup")]
)
@_retry_a_spurious_stop
def test_record_stopped_by_a_signal_keeps_every_sample(tmp_path, name, stopped_by):
    out, j = tmp_path / "rec.npz", tmp_path / "rec.json"
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli("record", "--port", emu.port, "--out", str(out), "--json", str(j))
        k = _signal_after(emu, proc, getattr(signal, name))
    err = proc.stderr.read().decode()
    assert proc.returncode == 0, err
    doc = json.loads(j.read_text())
    assert doc["stopped_by"] == stopped_by
    rec = Recording.load(out)
    assert len(rec) == doc["samples"] and k - 5 <= len(rec) <= k + 5
    assert not Path(f"{out}.partial").exists()


@_retry_a_spurious_stop
def test_record_killed_leaves_a_partial_folder_that_info_recovers(tmp_path):
    out, fixed = tmp_path / "rec.npz", tmp_path / "fixed.npz"
    chunk = 66  # about 1 s of samples (the default is 1000: 15 s)
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli("record", "--port", emu.port, "--out", str(out), "--chunk", str(chunk))
        k = _signal_after(emu, proc, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL and not out.exists()
    partial = Path(f"{out}.partial")
    info = subprocess.run(
        [sys.executable, "-m", "teleop.cli.main", "info", str(partial), "--recover", str(fixed)],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        timeout=60,
    )
    assert info.returncode == 0, info.stderr.decode()
    rec = Recording.load(fixed)
    print(f"SIGKILL after {k} records: {len(rec)} recovered")
    assert k - chunk - 5 <= len(rec) <= k  # at most one chunk lost
    np.testing.assert_allclose(np.diff(rec.t), PERIOD_S, atol=1e-9)


def test_run_stopped_before_its_session_writes_the_json_and_exits_1(model, tmp_path):
    """A signal while the port opens or the cell is built: no session ran, and --json says so."""
    j = tmp_path / "r.json"
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli(
            "run",
            "--glove",
            f"serial:{emu.port}",
            "--model",
            str(model),
            "--json",
            str(j),
            "--quiet",
            "--robot",
            "panda",  # the slowest cell to build
        )
        deadline = time.monotonic() + 60
        while emu.records_sent < 1:  # the port is open, the cell not built yet
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.001)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
    err = proc.stderr.read().decode()
    doc = json.loads(j.read_text())
    if "session" in doc:  # {"session": null}: the signal came before the session (nearly always)
        assert proc.returncode == 1 and "stopped by SIGTERM outside the session" in err
        assert doc["ended_by"] == "sigterm" and doc["samples"] == 0
    else:  # a machine fast enough to start the session first: an ordinary interrupted run
        assert proc.returncode == 0 and doc["ended_by"] == "sigterm"
    assert "Traceback" not in err


SECOND_AFTER_S = [0.0, 0.005, 0.02, 0.05]
"""When the second signal follows the first: at once, and within the 50 ms a second Ctrl-C
takes."""


@pytest.mark.parametrize("gap_s", SECOND_AFTER_S, ids=[f"{g * 1e3:g}ms" for g in SECOND_AFTER_S])
@pytest.mark.parametrize("first,second", [("SIGINT", "SIGINT"), ("SIGTERM", "SIGINT")])
@_retry_a_spurious_stop
def test_a_second_signal_during_the_ending_loses_no_output(model, tmp_path, first, second, gap_s):
    """The first signal ends the session; the second, while the outputs are written, waits for
    them: the .json and the .rrd are complete and nothing is left beside them, whenever the
    second comes. The exit status is what the first made it (0), or says the second: 130, or
    killed by SIGINT when it came as the interpreter was exiting, the outputs written."""
    j, r = tmp_path / "r.json", tmp_path / "r.rrd"
    with CyberGloveEmulator(default_raw(), realtime=True, loop=True) as emu:
        proc = _cli(
            "run",
            "--glove",
            f"serial:{emu.port}",
            "--model",
            str(model),
            "--rrd",
            str(r),
            "--json",
            str(j),
            "--quiet",
        )
        _await_session(emu, proc, started=Path(f"{r}.partial"))
        proc.send_signal(getattr(signal, first))
        time.sleep(gap_s)
        if proc.poll() is None:
            proc.send_signal(getattr(signal, second))
        proc.wait(timeout=30)
    err = proc.stderr.read().decode()
    assert proc.returncode in (0, 130, -signal.SIGINT), err
    assert "Traceback" not in err
    left = sorted(p.name for p in tmp_path.iterdir())
    assert j.is_file(), (proc.returncode, left, err)
    doc = json.loads(j.read_text())
    # two signals pending at once are handled in signal-number order: SIGINT first
    assert doc["ended_by"] in ("interrupted", first.lower())
    assert rrd_problem(r) is None and len(read_rrd(r)["glove/angles_deg"]["sample"]) > 0
    assert left == ["r.json", "r.rrd"], (proc.returncode, err)
