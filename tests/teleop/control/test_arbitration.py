"""teleop.control.arbitration: alternating motion commands stop the arm, a held command jogs."""

from __future__ import annotations

import numpy as np
import pytest

from teleop.commands.command import Command
from teleop.commands.script import ScriptEntry, parse_command_script
from teleop.control.arbitration import CommandArbiter
from teleop.control.config import MAX_JOG_SPEED_MPS, JogConfig
from teleop.control.script_runner import run_script
from teleop.control.status import JogStatus
from teleop.errors import TeleopError

SAMPLE_S = 0.015


def _alternating(a: Command, b: Command, per_samples: int, duration_s: float) -> list[ScriptEntry]:
    """``a`` and ``b`` in turn, each for ``per_samples`` glove samples."""
    n = int(duration_s / (SAMPLE_S * per_samples))
    return [ScriptEntry(a if k % 2 == 0 else b, SAMPLE_S * per_samples) for k in range(n)]


@pytest.mark.parametrize("mode", ["hold", "latched"])
@pytest.mark.parametrize("speed", [0.10, MAX_JOG_SPEED_MPS])
@pytest.mark.parametrize("per_samples", [1, 2, 6])
def test_commands_alternating_within_the_window_stop_the_arm(mode, speed, per_samples):
    # per sample (15 ms on 10 ms ticks) the first of each pair used to win two ticks of three
    entries = _alternating(Command.X_MINUS, Command.X_PLUS, per_samples, 2.0)
    r = run_script(entries, config=JogConfig(mode=mode, linear_speed_mps=speed))
    travel = np.linalg.norm(r.tcp_pos_m - r.tcp_pos_m[0], axis=1)
    assert travel.max() < 2e-3  # measured 0.08 / 0.18 / 1.3 mm
    assert r.tcp_speed_mps.max() < 0.02
    assert JogStatus.CONFLICT in r.status
    # from the second switch on, every tick of the stream is CONFLICT
    after = r.t_s > 2 * per_samples * SAMPLE_S + 0.015
    assert all(s is JogStatus.CONFLICT for s, a in zip(r.status[:-1], after[:-1], strict=True) if a)


def test_a_stop_interleaved_with_a_jog_is_a_conflict_too():
    entries = _alternating(Command.Y_PLUS, Command.STOP, 1, 2.0)
    r = run_script(entries, config=JogConfig(linear_speed_mps=MAX_JOG_SPEED_MPS))
    assert np.linalg.norm(r.tcp_pos_m[-1] - r.tcp_pos_m[0]) < 1e-3
    assert JogStatus.CONFLICT in r.status


def test_a_held_command_still_travels_speed_times_time():
    r = run_script(parse_command_script("X+ 1.5"), config=JogConfig(linear_speed_mps=0.10))
    v = np.gradient(r.tcp_pos_m[:, 0], r.t_s)
    assert np.median(v[60:140]) == pytest.approx(0.10, rel=0.02)
    assert JogStatus.CONFLICT not in r.status


def test_one_clean_change_of_command_is_not_delayed():
    r = run_script(parse_command_script("X+ 0.6; Y- 0.6"), config=JogConfig())
    assert JogStatus.CONFLICT not in r.status
    i = int(np.searchsorted(r.t_s, 0.65))
    assert r.tcp_speed_mps[i] > 0.005  # Y- under way 50 ms after the change


def test_a_held_command_resumes_after_the_alternation_ends():
    entries = _alternating(Command.X_MINUS, Command.X_PLUS, 1, 0.6)
    entries.append(ScriptEntry(Command.Z_PLUS, 1.5))
    r = run_script(entries, config=JogConfig())
    z = r.tcp_pos_m[:, 2] - r.tcp_pos_m[0, 2]
    assert z[-1] > 0.09  # 1.5 s of Z+ less the window and the ramp
    assert r.status[-1] is JogStatus.OK


def test_the_arbiter_rule():
    a = CommandArbiter(0.1)
    assert a.offer(Command.X_PLUS, 0.0)
    assert a.offer(Command.X_PLUS, 0.015)
    assert a.offer(Command.Y_MINUS, 0.03)  # one switch: passed on
    assert not a.offer(Command.X_PLUS, 0.09)  # a second within 0.1 s: conflict
    assert a.in_conflict(0.15) and not a.in_conflict(0.20)
    assert not a.offer(Command.X_PLUS, 0.18)  # alone for 0.09 s only
    assert a.offer(Command.X_PLUS, 0.195)  # alone for more than the window
    assert a.offer(Command.Y_PLUS, 0.5) and a.switches == 3
    with pytest.raises(TeleopError, match="expected a motion command"):
        a.offer(Command.SAVE_POSE, 1.0)
    with pytest.raises(TeleopError, match="window_s"):
        CommandArbiter(0.0)
