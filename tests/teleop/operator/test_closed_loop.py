"""Closed-loop figures on a scripted session whose false commands are known."""

from __future__ import annotations

import numpy as np
import pytest

from glove.io.recording import NO_LABEL, Phase, Recording
from teleop.commands import Command, CommandMap
from teleop.operator.closed_loop import closed_loop_figures, percentiles
from teleop.operator.truth import score_spotting

PERIOD = 0.015
CLASSES = tuple(f"G{i}" for i in range(1, 11))
# (start [s], phase, gesture) of the operator's glove: rest, G1 (STOP), G2 (X+), G1
SEGMENTS = [
    (0.0, Phase.REST, None),
    (0.5, Phase.TRANSITION, None),
    (1.0, Phase.HOLD, "G1"),
    (2.0, Phase.TRANSITION, None),
    (2.6, Phase.HOLD, "G2"),
    (4.0, Phase.TRANSITION, None),
    (4.6, Phase.HOLD, "G1"),
]
END_S = 6.0
INTENTS = [(0.5, Command.STOP), (2.0, Command.X_PLUS), (4.0, Command.STOP)]
KINDS = ["stop", "jog", "stop"]


def _truth() -> Recording:
    t = np.arange(0.0, END_S, PERIOD)
    label = np.full(t.size, NO_LABEL, dtype=np.int64)
    phase = np.zeros(t.size, dtype=np.int64)
    for k, (t0, ph, g) in enumerate(SEGMENTS):
        t1 = SEGMENTS[k + 1][0] if k + 1 < len(SEGMENTS) else END_S
        sel = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        phase[sel] = int(ph)
        if g is not None:
            label[sel] = CLASSES.index(g)
    return Recording(
        t=t,
        angles=np.zeros((t.size, 22)),
        button=np.ones(t.size, dtype=bool),  # translations: the button stays pressed
        label=label,
        phase=phase,
        user=np.ones(t.size, dtype=np.int64),
        class_names=CLASSES,
        source="test",
    )


def _ticks(spots, cmap):
    """10 ms ticks: the command of the reported gesture; the TCP moves 0.1 m/s along it."""
    tick_t = np.round(np.arange(0.01, END_S + 1e-9, 0.01), 6)
    times = [t for t, _ in spots]
    cmds, pos = [], [np.zeros(3)]
    for s in tick_t:
        k = int(np.searchsorted(times, s - 0.01 + 1e-9, side="right")) - 1
        g = spots[k][1] if k >= 0 else None
        c = cmap.lookup(g, True) if g is not None else Command.NONE
        cmds.append(c)
        v = np.zeros(3)
        if c.is_translation:
            v[c.axis] = 0.1 * c.sign
        pos.append(pos[-1] + 0.01 * v)
    return tick_t, cmds, np.array(pos[1:])


def _figures(spots):
    cmap = CommandMap.paper()
    truth = _truth()
    score = score_spotting(truth, spots, CLASSES)
    tick_t, cmds, pos = _ticks(spots, cmap)
    return closed_loop_figures(
        truth,
        score,
        spots,
        cmap,
        intents=INTENTS,
        intent_kinds=KINDS,
        tick_t_s=tick_t,
        tick_command=cmds,
        tcp_pos_m=pos,
        session_s=END_S,
        task_time_s=5.0,
        oracle_time_s=2.0,
        jog_speed_mps=0.1,
    )


def test_an_insertion_in_a_transition_is_one_false_motion_command_with_its_cause_and_path():
    # G3 (X-) reported for 0.15 s while the hand moves from G1 to G2: the one false command
    spots = [(1.11, "G1"), (2.31, "G3"), (2.46, None), (2.715, "G2"), (4.305, None), (4.71, "G1")]
    fig = _figures(spots)
    assert fig.false_commands == 1 and fig.false_motion_commands == 1
    (f,) = fig.false
    assert (f.gesture, f.command, f.kind) == ("G3", "X-", "insertion")
    assert f.cause == "G1->G2 jog"
    assert f.motion_m == pytest.approx(0.015, abs=0.0015)  # 0.1 m/s for 0.15 s, then still
    d = fig.to_dict()
    assert d["false_commands_per_hour"] == pytest.approx(3600 / END_S)
    assert d["unintended_motion_m"] == pytest.approx(f.motion_m)
    assert d["efficiency"] == pytest.approx(0.4)
    lat = d["latency_ms"]["intent_to_command"]
    assert lat["n"] == 3 and 600 <= lat["p50"] <= 730  # STOP 0.61 s, X+ 0.72 s, STOP 0.72 s
    assert d["latency_ms"]["command_to_motion"]["p95"] <= 20  # the TCP moves on the next tick


def test_a_false_stop_is_a_false_command_but_no_false_motion_command():
    spots = [(1.11, "G1"), (2.715, "G2"), (4.1, "G1"), (4.2, None), (4.71, "G1")]
    fig = _figures(spots)
    assert fig.false_commands == 0  # G1 in the transition to G1 matches the next hold
    spots = [(1.11, "G1"), (1.9, None), (2.3, "G5"), (2.4, None), (2.715, "G2"), (4.71, "G1")]
    fig = _figures(spots)
    assert [(f.gesture, f.command, f.motion) for f in fig.false] == [("G5", "Y-", True)]
    spots = [(1.11, "G1"), (2.715, "G2"), (4.305, None), (4.4, "G10"), (4.5, None), (4.71, "G1")]
    fig = _figures(spots)
    assert [(f.command, f.motion, f.cause) for f in fig.false] == [
        ("VACUUM_ON", True, "G2->G1 stop")
    ]


def test_a_substitution_counts_with_the_command_reported_instead():
    spots = [(1.11, "G1"), (2.0, None), (2.715, "G4"), (4.305, None), (4.71, "G1")]
    fig = _figures(spots)
    (f,) = fig.false
    assert (f.kind, f.gesture, f.command, f.previous, f.next) == (
        "substitution",
        "G4",
        "Y+",
        "G1",
        "G2",
    )
    assert f.motion_m == pytest.approx(0.159, abs=0.002)  # 1.59 s of Y- at 0.1 m/s


def test_a_report_lingering_into_a_hold_is_no_false_command():
    # G1 (STOP) still reported when the hand has reached G2, then G2: late, but nothing new
    spots = [(1.11, "G1"), (2.9, "G2"), (4.305, None), (4.71, "G1")]
    assert _figures(spots).false_commands == 0


def test_no_false_command_and_the_percentiles_of_nothing():
    spots = [(1.11, "G1"), (2.715, "G2"), (4.305, None), (4.71, "G1")]
    fig = _figures(spots)
    assert fig.false_commands == 0 and fig.to_dict()["false_commands_per_hour"] == 0.0
    assert percentiles([]) == {"p50": None, "p95": None, "n": 0}
