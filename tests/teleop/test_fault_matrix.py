"""The serial-fault matrix: every emulator fault during a held Y+ jog at 0.10 m/s, on the pty
emulator through a real wall-clock Session (:mod:`tests.support.faults`, also
``python -m tests.support.faults``).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.faults import FAULTS, HELD_RECORDS, FaultCase, format_table, run_fault

NO_MOTION_AFTER_S = 0.030
STILL_WITHIN_S = 0.100
MAX_TRAVEL_M = 0.005
SETTLED_WITHIN_S = 0.150  # within 0.2 mm of rest, as the watchdog tests define it (servo rebound)


def _run_to_the_fault(case: FaultCase, held: int = HELD_RECORDS):
    """``run_fault(case)``, once more if the session stopped before the fault came.

    A stop before the emulator's fault is the watchdog seeing a reader thread the scheduler
    starved, not a silent glove (a known limit, docs/safety.md; issue 18 moves the reader out of
    the control loop's way): the suite then runs the case a second time instead of failing on the
    scheduler. Both runs stopping early still fails.
    """
    out = run_fault(case, held=held)
    if sum(out.result.command_samples.values()) < held:
        out = run_fault(case, held=held)
    return out


@pytest.mark.parametrize("case", FAULTS, ids=[c.name for c in FAULTS])
def test_a_serial_fault_during_a_held_jog_halts_within_the_targets(case: FaultCase):
    out = _run_to_the_fault(case)
    r = out.result
    status = r.statuses_seen[-1]  # latched to the end
    assert status in case.statuses, (status, case.statuses)
    assert r.ended_by == {"GLOVE_TIMEOUT": "glove_timeout", "GLOVE_LOST": "glove_lost"}[status]
    assert r.error, "the result names the fault"
    assert r.status_ticks[status] >= 1
    assert r.command_samples == {"Y+": HELD_RECORDS}, "the jog was held up to the fault"
    h = out.halt
    assert set(h) >= {"last_sample_s", "fault_s", "stop_s", "settle_s", "travel_m"}
    # the jog was at speed when the fault came: the last 0.1 s before it moved ~10 mm
    k = int(np.searchsorted(r.tick_t_s, h["last_sample_s"]))
    assert np.linalg.norm(r.tcp_pos_m[k] - r.tcp_pos_m[k - 10]) > 0.009
    assert out.after_last("fault_s") <= NO_MOTION_AFTER_S + 1e-9
    assert out.last_target_change_s <= NO_MOTION_AFTER_S + 1e-9  # no new motion commanded
    assert out.after_last("stop_s") <= STILL_WITHIN_S + 1e-9  # the TCP goes no further
    assert out.after_last("settle_s") <= SETTLED_WITHIN_S + 1e-9
    assert h["travel_m"] <= MAX_TRAVEL_M
    assert h["wall_latency_s"] is not None and h["wall_latency_s"] < 0.1
    assert case.name in format_table([out])


def test_a_silence_after_an_even_indexed_sample_halts_within_the_targets_too():
    """Samples fall on a 15 ms grid, ticks on 10 ms: after sample 59 (0.885 s) the watchdog's tick
    is 25 ms later, after sample 60 (0.900 s, on the 30 ms grid) 30 ms later, and the arm goes
    0.5 mm further (docs/safety.md); both within the targets."""
    mute = next(c for c in FAULTS if c.name == "mute").at(HELD_RECORDS + 1)
    out = _run_to_the_fault(mute, held=HELD_RECORDS + 1)
    assert out.result.command_samples == {"Y+": HELD_RECORDS + 1}
    assert out.after_last("fault_s") == pytest.approx(0.030, abs=1e-9)
    assert out.last_target_change_s <= NO_MOTION_AFTER_S + 1e-9
    assert out.after_last("stop_s") <= STILL_WITHIN_S + 1e-9
    assert out.halt["travel_m"] <= MAX_TRAVEL_M
