"""Render the cell offscreen mid-pick (box_medium held over the tray): docs/images/cell.png.

    .venv/bin/python scripts/render_cell.py [--out docs/images/cell.png] [--at 6.5]

Runs the scripted pick and place of ``docs/robot-cell.md`` (the golden case's,
``teleop.control.script_runner.PICK_AND_PLACE_SCRIPT``) up to ``--at`` seconds of simulated time and
renders it from a free camera framing the arm and the table (closer than the model's ``overview``
camera, which the videos use). Headless, it needs OSMesa
(``apt-get install libosmesa6``); ``MUJOCO_GL=osmesa`` is set when no display is.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

FRAME_LOOKAT_M = (0.42, 0.06, 0.36)
"""The picture's camera looks between the arm and the table, at table height [m]."""
FRAME_DISTANCE_M = 1.6
FRAME_AZIMUTH = 148.0
"""From the front right of the table, as the ``overview`` camera, but closer [deg]."""


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("docs/images/cell.png"))
    p.add_argument("--at", type=float, default=6.5, help="simulated seconds into the script")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    args = p.parse_args(argv)
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "osmesa"  # before mujoco is first imported

    from teleop.commands.script import parse_command_script
    from teleop.control.script_runner import PICK_AND_PLACE_SCRIPT, run_script
    from teleop.sim.cell import Cell
    from teleop.sim.render import CellRenderer, OrbitCamera, write_png

    entries, left = [], args.at
    for e in parse_command_script(PICK_AND_PLACE_SCRIPT):
        if left <= 0:
            break
        entries.append(type(e)(e.command, min(e.duration_s, left)) if e.duration_s else e)
        left -= e.duration_s
    cell = Cell()
    run_script(entries, cell=cell)
    camera = OrbitCamera(
        lookat=FRAME_LOOKAT_M, distance=FRAME_DISTANCE_M, azimuth=FRAME_AZIMUTH, elevation=-28.0
    )
    with CellRenderer(cell.model, width=args.width, height=args.height, camera=camera) as r:
        frame = r.render(cell.data)
    write_png(args.out, frame)
    print(f"{args.out}: {args.width}x{args.height} px at t={args.at} s, attached {cell.attached()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
