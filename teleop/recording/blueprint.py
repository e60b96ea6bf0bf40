"""The layouts a recording opens with: Rerun blueprints for sessions and for the experiments.

Without a blueprint the viewer guesses a grid of small panels, and its 3D camera frames every
entity, so the floor makes the arm a speck. :func:`cell_blueprint` is the layout of ``run``,
``jog`` and ``demo``::

    +--------------------------------+------------------------+
    |                                | glove: 22 angles [deg] |
    |                                +------------------------+
    |  cell (3D): arm, table, tray,  | button, fresh gesture  |
    |  boxes, TCP path, held box     +------------------------+
    |  (camera on the table)         | net 1 / net 2 outputs  |
    |                                +------------------------+
    +--------------------------------+ gesture, command,      |
    |  TCP x, y, z [m]               | status, grip (changes) |
    +--------------------------------+------------------------+

:func:`experiment_blueprint` lays out one experiment file (``reproduce --rrd``,
``evaluate --rrd``): one tab per stream (configuration and user) on the ``sample`` time line,
with the sensors of the paper's Fig. 3 (x1, x3, x10) in a plot of their own and the errors of
Table III in a text log. The entity paths are those of :mod:`teleop.recording.recorder` and
:mod:`teleop.recording.experiment`.
"""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from teleop.recording.timelines import SAMPLE, SIM_TIME

__all__ = [
    "CAMERA_LOOK_AT_M",
    "CAMERA_POSITION_M",
    "cell_blueprint",
    "cell_view",
    "experiment_blueprint",
]

CAMERA_POSITION_M = (1.30, -0.90, 0.90)
"""Where the 3D view's eye starts [m, world]: front right of the table, above it (near the MJCF's
``overview`` camera)."""
CAMERA_LOOK_AT_M = (0.42, 0.02, 0.38)
"""What it looks at [m, world]: between the arm's base and the table's centre, at table height."""

TEXT_ENTITIES = (
    "spotting/gesture",
    "teleop/command",
    "teleop/status",
    "teleop/attached",
)
"""The change-only text logs of a session, in the order of the log view."""


def cell_view(origin: str = "world", name: str = "cell") -> rrb.Spatial3DView:
    """The 3D view of the cell with its camera on the table and the arm."""
    return rrb.Spatial3DView(
        origin=origin,
        name=name,
        eye_controls=rrb.EyeControls3D(
            kind=rrb.Eye3DKind.Orbital,
            position=CAMERA_POSITION_M,
            look_target=CAMERA_LOOK_AT_M,
            eye_up=(0.0, 0.0, 1.0),
        ),
        line_grid=rrb.LineGrid3D(visible=False),
    )


def cell_blueprint() -> rrb.Blueprint:
    """The layout of a session recording (``run``, ``jog``, ``demo``); see the module docstring."""
    left = rrb.Vertical(
        cell_view(),
        rrb.TimeSeriesView(origin="plots/tcp_pos_m", name="TCP position [m]"),
        row_shares=[4, 1],
    )
    right = rrb.Vertical(
        rrb.TimeSeriesView(origin="glove/angles_deg", name="glove angles [deg]"),
        rrb.TimeSeriesView(
            name="button, fresh gesture",
            contents=["glove/button", "spotting/fresh"],
        ),
        rrb.TimeSeriesView(origin="spotting/net1", name="net 1 (gestures)"),
        rrb.TimeSeriesView(origin="spotting/net2", name="net 2 (non-gestures)"),
        rrb.TextLogView(name="gesture · command · status · grip", contents=list(TEXT_ENTITIES)),
        row_shares=[2, 1, 2, 1.5, 2],
    )
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 2]),
        *_panels(SIM_TIME),
    )


def experiment_blueprint(streams: Sequence[str]) -> rrb.Blueprint:
    """The layout of one experiment file: a tab per stream prefix (e.g. ``"ours/user1"``)."""
    tabs = []
    for prefix in streams:
        tabs.append(
            rrb.Horizontal(
                rrb.Vertical(
                    rrb.TimeSeriesView(
                        origin=f"{prefix}/glove/fig3", name="x1, x3, x10 [deg] (Fig. 3)"
                    ),
                    rrb.TimeSeriesView(origin=f"{prefix}/glove/angles_deg", name="22 angles [deg]"),
                    rrb.TimeSeriesView(origin=f"{prefix}/truth/phase", name="truth phase"),
                    row_shares=[2, 2, 1],
                ),
                rrb.Vertical(
                    rrb.TimeSeriesView(origin=f"{prefix}/spotting/net1", name="net 1"),
                    rrb.TimeSeriesView(origin=f"{prefix}/spotting/net2", name="net 2"),
                    rrb.TextLogView(
                        name="truth · spots · errors",
                        contents=[
                            f"{prefix}/truth/label",
                            f"{prefix}/spotting/gesture",
                            f"{prefix}/errors",
                        ],
                    ),
                    row_shares=[2, 1, 2],
                ),
                name=prefix.replace("/", " · "),
            )
        )
    return rrb.Blueprint(rrb.Tabs(*tabs), *_panels(SAMPLE))


def _panels(timeline: str) -> tuple[rrb.BlueprintPanel, rrb.SelectionPanel, rrb.TimePanel]:
    """Side panels folded away, the time panel a bar on ``timeline``: the views get the room."""
    return (
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=timeline, state="collapsed"),
    )
