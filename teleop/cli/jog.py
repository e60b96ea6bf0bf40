"""``glove-teleop jog``: drive the simulated cell from a command script, no glove."""

from __future__ import annotations

import argparse
import sys
import time

from teleop.cli import common, live
from teleop.cli.common import UsageError

HELP = (
    "drive the simulated cell from a command script ('X+ 1.0; STOP 0.5; VACUUM_ON 0; ...'), "
    "no glove"
)
DESCRIPTION = (
    "Runs a command script on the MuJoCo cell: each entry is a command held for that many seconds "
    "(motion commands arrive once per 15 ms glove sample, one-shot commands SAVE_POSE, VACUUM_ON "
    "and VACUUM_OFF fire once; NONE sends nothing). The control loop runs at 100 Hz with 2 ms "
    "physics. Prints a one-line summary; --json writes every control tick, a line each (t, "
    "command, status, tcp_pos, tcp_quat [w,x,y,z], q, attached) and a summary; --rrd writes a "
    "Rerun recording, --spawn/--connect stream it to a viewer, --viewer mujoco shows MuJoCo's "
    "viewer, --video renders an MP4."
)

MAX_SCRIPT_S = 600.0
"""Longest script accepted (simulated seconds)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--commands", required=True, metavar="SCRIPT", help="e.g. 'X+ 1.0; STOP 0.5; VACUUM_ON 0'"
    )
    common.add_mode(parser, None, "hold (hold-to-jog) or latched (default: JogConfig's)")
    parser.add_argument(
        "--speed",
        type=float,
        metavar="M_PER_S",
        help="TCP jog speed (default and limit: JogConfig's; the limit is ISO 10218-1's)",
    )
    parser.add_argument(
        "--angular-speed",
        type=float,
        metavar="RAD_PER_S",
        help="tool rotation speed (default and limit: JogConfig's)",
    )
    common.add_robot(parser)
    parser.add_argument("--rrd", metavar="PATH", help="write a Rerun recording here")
    live.add_live_arguments(parser)
    common.add_common(parser, json_out=True)


def run(args: argparse.Namespace) -> int:
    live.prepare_offscreen(args)  # before mujoco is imported
    from teleop.commands.script import parse_command_script, script_duration_s

    entries = parse_command_script(args.commands)
    total = script_duration_s(entries)
    if total <= 0:
        raise UsageError(
            "--commands: the script lasts 0 s; give at least one entry with a duration"
        )
    if total > MAX_SCRIPT_S:
        raise UsageError(
            f"--commands: the script lasts {total:g} s, more than the {MAX_SCRIPT_S:g} s accepted"
        )
    from teleop.control.config import JogConfig
    from teleop.control.script_runner import run_script
    from teleop.sim.cell import Cell

    given = (
        ("mode", args.mode),
        ("linear_speed_mps", args.speed),
        ("angular_speed_rps", args.angular_speed),
    )
    config = JogConfig(**{k: v for k, v in given if v is not None})
    progress = common.Progress("jog", quiet=args.quiet)
    cell = Cell(args.robot)
    # the recorder first: it checks --spawn/--viewer's display before any work
    with live.recorder_for(args, args.rrd) as rec, live.Extras(args, cell) as extras:

        def on_tick(k: int, n: int) -> None:
            progress.update()
            extras.after_tick()

        wall = time.perf_counter()
        result = run_script(
            entries,
            config=config,
            cell=cell,
            recorder=rec if rec.enabled else None,
            on_tick=on_tick,
        )
        wall = time.perf_counter() - wall
    progress.done()
    doc = result.to_json_dict()
    doc["summary"]["wall_time_s"] = wall
    if extras.video is not None:
        doc["summary"]["video"] = {"path": str(args.video), "frames": extras.video.writer.frames}
    if args.json is not None:
        common.write_json(args.json, doc)
    s = doc["summary"]
    pos = ", ".join(f"{x:.4f}" for x in s["final_tcp_pos"])
    print(
        f"jog: {s['ticks']} ticks ({s['duration_s']:.2f} s simulated, {wall:.2f} s wall), "
        f"final TCP ({pos}) m, "
        f"max TCP speed {s['max_tcp_speed_mps']:.3f} m/s, attached {s['attached']}, "
        f"statuses {', '.join(s['statuses_seen'])}",
        file=sys.stdout,
    )
    return 0
