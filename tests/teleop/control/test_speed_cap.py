"""The TCP never exceeds the configured speed, on any tick: jogs, RETURN_TO_POSE and LOOP.

Both measures: MuJoCo's site velocity at the end of each tick (``Cell.tcp_speed_mps``) and the
measured TCP position differenced over each 10 ms tick.
"""

from __future__ import annotations

import numpy as np
import pytest

from teleop.commands.command import Command
from teleop.commands.script import ScriptEntry, parse_command_script
from teleop.control.config import MAX_JOG_SPEED_MPS, JogConfig
from teleop.control.script_runner import JogRun, run_script

_TRANSLATIONS = [c for c in Command if c.is_translation]
_ROTATIONS = [c for c in Command if c.is_rotation]
_JOGS = _TRANSLATIONS + _ROTATIONS


def _return_script(rng: np.random.Generator) -> list[ScriptEntry]:
    """Jog somewhere, save one or two poses, jog far away, then RETURN_TO_POSE or LOOP."""
    entries: list[ScriptEntry] = []
    for _ in range(int(rng.integers(1, 3))):
        for _ in range(int(rng.integers(1, 3))):
            entries.append(ScriptEntry(_JOGS[rng.integers(len(_JOGS))], rng.uniform(0.2, 0.8)))
        entries.append(ScriptEntry(Command.SAVE_POSE, 0.0))
    for _ in range(int(rng.integers(1, 4))):
        entries.append(
            ScriptEntry(_TRANSLATIONS[rng.integers(len(_TRANSLATIONS))], rng.uniform(0.6, 2.0))
        )
    if rng.random() < 0.6:
        entries.append(
            ScriptEntry(_ROTATIONS[rng.integers(len(_ROTATIONS))], rng.uniform(0.2, 0.8))
        )
    entries.append(ScriptEntry(Command.STOP, 0.3))
    back = Command.LOOP if rng.random() < 0.4 else Command.RETURN_TO_POSE
    entries += [ScriptEntry(back, 4.0), ScriptEntry(Command.STOP, 0.5)]
    return entries


def _speeds(r: JogRun) -> tuple[np.ndarray, np.ndarray]:
    differenced = np.linalg.norm(np.diff(r.tcp_pos_m, axis=0), axis=1) / np.diff(r.t_s)
    return r.tcp_speed_mps, differenced


def _check(seed: int, speed: float) -> float:
    rng = np.random.default_rng(seed)
    entries = _return_script(rng)
    w = float(rng.choice([0.5, 1.0, 2.0]))
    r = run_script(entries, config=JogConfig(linear_speed_mps=speed, angular_speed_rps=w))
    measured, differenced = _speeds(r)
    assert measured.max() <= speed, f"seed {seed}: MuJoCo TCP speed {measured.max():.5f} m/s"
    assert differenced.max() <= speed, f"seed {seed}: differenced {differenced.max():.5f} m/s"
    back = [c in (Command.RETURN_TO_POSE, Command.LOOP) for c in r.command]
    return float(measured[np.asarray(back)].max(initial=0.0))


@pytest.mark.parametrize("seed", [0, 3, 13])
def test_return_and_loop_from_random_starts_stay_under_the_speed_on_every_tick(seed):
    # these seeds' returns reach 0.2463-0.2472 m/s at --speed 0.25 (0.2494 / 0.2502 differenced
    # before the headroom)
    assert _check(seed, MAX_JOG_SPEED_MPS) > 0.24


@pytest.mark.parametrize(("script", "speed"), [("X+ 1.5; STOP 1.0", 0.10), ("Y+ 2.0", 0.25)])
def test_a_long_jog_stays_under_the_speed_on_every_tick(script, speed):
    # X+ at 0.10 m/s measured 0.100125 m/s differenced before the headroom
    measured, differenced = _speeds(
        run_script(parse_command_script(script), config=JogConfig(linear_speed_mps=speed))
    )
    assert measured.max() <= speed and differenced.max() <= speed
    assert differenced.max() > 0.98 * speed  # and it is not held far below


@pytest.mark.slow
@pytest.mark.parametrize("speed", [0.10, MAX_JOG_SPEED_MPS])
def test_forty_random_returns_and_loops_stay_under_the_speed(speed):
    fastest = max(_check(seed, speed) for seed in range(100, 140))
    assert fastest > 0.9 * speed
