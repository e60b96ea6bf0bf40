"""The serial-fault matrix: every emulator fault during a held jog, through a real live Session.

Each case streams a held Y+ jog (the wrist button pressed and a spotter that reports G4 on every
sample: Y+ in Table I, at the controller's 0.10 m/s) from the realtime pty emulator
(:mod:`glove.cyberglove.emulator`) to the serial driver, then the emulator fails in one of the
ways a flaky cable does. The session runs on
the wall clock (``live``), as ``glove-teleop run --glove serial:PORT`` does. What each case
measures is :class:`FaultOutcome`; ``python -m tests.support.faults`` prints the halt table of
docs/safety.md, and ``tests/teleop/test_fault_matrix.py`` holds every case to the targets.
"""

from __future__ import annotations

import argparse
import platform
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glove.cyberglove.driver import CyberGloveII
from glove.cyberglove.emulator import CyberGloveEmulator, default_raw
from glove.sample import GloveSample
from spotting.spot import Spot
from teleop.commands.command_map import CommandMap
from teleop.control.controller import JogController
from teleop.control.loop import TickState
from teleop.session import EndReason, Session, SessionResult
from teleop.sim.cell import Cell

__all__ = [
    "FAULTS",
    "HELD_RECORDS",
    "FaultCase",
    "FaultOutcome",
    "format_table",
    "main",
    "run_fault",
]

HELD_RECORDS = 60
"""Records of the held jog before the fault (0.9 s: past the 0.5 s ramp to full jog speed)."""


@dataclass(frozen=True)
class FaultCase:
    """One serial fault: the emulator's option that makes it, and the status it must end with.

    ``also``: another status that is as right (a pulled cable is seen either as the silence, by
    the watchdog, or as the driver's hang-up error, whichever comes first).
    """

    name: str
    option: str
    emulator_kwargs: dict
    status: str
    also: str | None = None

    @property
    def statuses(self) -> tuple[str, ...]:
        """Every status the case may end with."""
        return (self.status,) if self.also is None else (self.status, self.also)

    def at(self, held: int) -> FaultCase:
        """The same fault after ``held`` records instead of :data:`HELD_RECORDS`."""

        def move(v: object) -> object:
            if isinstance(v, dict):
                return {held if k == HELD_RECORDS else k: x for k, x in v.items()}
            return held if v == HELD_RECORDS else v

        kwargs = {k: move(v) for k, v in self.emulator_kwargs.items()}
        return FaultCase(self.name, self.option, kwargs, self.status, self.also)


FAULTS: tuple[FaultCase, ...] = (
    FaultCase("mute", "silent_after", {"silent_after": HELD_RECORDS}, "GLOVE_TIMEOUT"),
    FaultCase(
        "cable pulled",
        "pull_cable_after",
        {"pull_cable_after": HELD_RECORDS},
        "GLOVE_TIMEOUT",
        also="GLOVE_LOST",
    ),
    # A reported error ends GLOVE_LOST when the reader thread delivers it in time; on a busy
    # machine the reader can be descheduled past the 25 ms watchdog, which then stops the arm the
    # same way as GLOVE_TIMEOUT (seen in CI for "es" with two test processes running): both are
    # the safe stop, and the halt figures are asserted either way.
    FaultCase(
        "eg", "unplug_after", {"unplug_after": HELD_RECORDS}, "GLOVE_LOST", also="GLOVE_TIMEOUT"
    ),
    FaultCase(
        "e?", "errors", {"errors": {HELD_RECORDS: b"e?"}}, "GLOVE_LOST", also="GLOVE_TIMEOUT"
    ),
    FaultCase(
        "es", "errors", {"errors": {HELD_RECORDS: b"es"}}, "GLOVE_LOST", also="GLOVE_TIMEOUT"
    ),
    FaultCase("garbage", "babble_after", {"babble_after": HELD_RECORDS}, "GLOVE_TIMEOUT"),
    # a hiccup that `record` waits out (--max-silence) must still stop a live session at once
    FaultCase("pause 0.3 s", "pauses", {"pauses": {HELD_RECORDS: 0.3}}, "GLOVE_TIMEOUT"),
    FaultCase(
        "status byte unplugged",
        "status_unplugged_after",
        {"status_unplugged_after": HELD_RECORDS},
        "GLOVE_LOST",
    ),
)
"""Every fault the emulator can make (the issue's list)."""


class _HeldY:
    """A spotter that reports G4 on every sample (Y+ with the button in Table I)."""

    gesture_classes = ("G4",)
    nongesture_classes = ()

    def reset(self) -> None:
        pass

    def push(self, sample: GloveSample) -> Spot:
        return Spot(sample.t, "G4", False, "G4", np.zeros(1))


@dataclass(frozen=True)
class FaultOutcome:
    """What one fault case did, in session time measured from the last glove sample.

    Attributes:
        case: the fault.
        result: the session's result (``ended_by``, ``error``, ``halt``).
        last_target_change_s: from the last sample to the start of the last tick that changed the
            arm's joint targets (the fault stop's own tick: no motion is commanded after it).
    """

    case: FaultCase
    result: SessionResult
    last_target_change_s: float

    @property
    def halt(self) -> dict:
        """The result's halt figures (a fault always has them)."""
        assert self.result.halt is not None
        return self.result.halt

    def after_last(self, key: str) -> float:
        """``halt[key]`` less the last sample's session time [s]."""
        v = self.halt[key]
        return float("nan") if v is None else float(v) - float(self.halt["last_sample_s"])


def run_fault(case: FaultCase, *, held: int = HELD_RECORDS) -> FaultOutcome:
    """Run one fault case through a wall-clock session on the pty emulator."""
    cell = Cell()
    ctrl = JogController(cell)
    targets: list[tuple[float, np.ndarray]] = []

    def watch(st: TickState) -> None:
        targets.append((st.s, np.array(cell.data.ctrl[cell.actuator_ids], dtype=np.float64)))

    raw = default_raw(held + 200)
    buttons = np.ones(len(raw), dtype=bool)
    with CyberGloveEmulator(raw, buttons, realtime=True, **case.emulator_kwargs) as emu:
        glove = CyberGloveII(emu.port)
        try:
            session = Session(glove, _HeldY(), CommandMap.paper(), ctrl, cell, listeners=[watch])
            result = session.run()
        finally:
            glove.close()
    dt = session.loop.control_period_s
    last_change = -np.inf
    for (_, a), (s, b) in zip(targets, targets[1:], strict=False):
        if not np.array_equal(a, b):
            last_change = s - dt  # the tick's start
    last = result.halt["last_sample_s"] if result.halt else None
    last_s = float("nan") if last is None else float(last)
    return FaultOutcome(case, result, float(last_change - last_s))


def _ms(x: float) -> str:
    return f"{x * 1e3:.0f} ms"


def format_table(outcomes: Sequence[FaultOutcome]) -> str:
    """The halt table (Markdown), one row per fault."""
    head = (
        "| fault (emulator option) | status | `ended_by` | fault stop after last sample "
        "| last motion commanded | TCP furthest at | furthest travel | settled (0.2 mm) "
        "| wall latency |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    )
    rows = [head]
    for o in outcomes:
        h = o.halt
        status = next((s for s in o.result.statuses_seen if s.startswith("GLOVE")), "-")
        wall = h.get("wall_latency_s")
        rows.append(
            f"| {o.case.name} (`{o.case.option}`) | {status} | {o.result.ended_by} "
            f"| {_ms(o.after_last('fault_s'))} | {_ms(o.last_target_change_s)} "
            f"| {_ms(o.after_last('stop_s'))} | {h['travel_m'] * 1e3:.1f} mm "
            f"| {_ms(o.after_last('settle_s'))} | {'-' if wall is None else _ms(float(wall))} |"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    """``python -m tests.support.faults``: run the matrix and print the halt table."""
    ap = argparse.ArgumentParser(prog="python -m tests.support.faults", description=__doc__)
    ap.add_argument("--only", action="append", help="run only this fault (by name); repeatable")
    ap.add_argument(
        "--held",
        type=int,
        default=HELD_RECORDS,
        metavar="N",
        help=f"records of the held jog before the fault (default {HELD_RECORDS}: the last sample "
        "has an odd index; an even count puts it on the 30 ms grid, whose stop comes 5 ms later)",
    )
    args = ap.parse_args(argv)
    if args.held < 40:
        ap.error("--held: expected at least 40 records (the jog must reach its speed)")
    cases = [c.at(args.held) for c in FAULTS if not args.only or c.name in args.only]
    outcomes = [run_fault(c, held=args.held) for c in cases]
    print(format_table(outcomes))
    print(
        f"\n{len(outcomes)} faults, held Y+ jog at 0.10 m/s for {args.held} records; "
        f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}"
    )
    bad = [o.case.name for o in outcomes if o.result.ended_by == EndReason.END.value]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
