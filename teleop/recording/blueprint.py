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

Both open a recording as a whole, not as a stream replayed from t = 0 (Rerun's default for a
file): the time panel *follows* the latest data (a finished file opens with the cursor at its end;
a live session keeps the cursor on the newest sample), and every plot shows its whole time line
(:data:`WHOLE_TIMELINE`) rather than the data up to the cursor. Plots of many series (the 22 glove
angles, a net's outputs) hide their legend, which would cover most of the plot (hover a line for
its name); plots of a few series keep a legend in the top-left corner. Text logs show the session
time, the entity and the text, without the log-level column.
"""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb
from rerun.blueprint.encodings import TextLogColumn, TimelineColumn

from teleop.recording.timelines import SAMPLE, SIM_TIME

__all__ = [
    "CAMERA_LOOK_AT_M",
    "CAMERA_POSITION_M",
    "LEGEND_MAX_SERIES",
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

MANY = 99
"""The series count of a plot whose count depends on the model (a net's outputs: one per class):
always more than a legend takes."""

LEGEND_MAX_SERIES = 6
"""The most series a plot shows a legend for. A legend of more entries covers the data: in the
web viewer the 22-entry glove legend took a fifth of its plot and still showed only 5 names."""

OTHER_TIMELINES = (SIM_TIME, SAMPLE, "log_time", "log_tick")
"""Every time line a recording may have (Rerun adds ``log_time`` and ``log_tick`` to each row)."""

WHOLE_TIMELINE = rrb.VisibleTimeRange(
    SIM_TIME,
    start=rrb.TimeRangeBoundary.infinite(),
    end=rrb.TimeRangeBoundary.infinite(),
)
"""A plot's visible range on ``sim_time``: the whole time line, whatever the cursor."""


def plot(
    name: str,
    *,
    origin: str | None = None,
    contents: Sequence[str] | None = None,
    series: int,
    timeline: str = SIM_TIME,
) -> rrb.TimeSeriesView:
    """A time-series view of ``series`` lines over the whole of ``timeline``, with a legend in the
    top-left corner when there are at most :data:`LEGEND_MAX_SERIES` of them, else none."""
    whole = (
        WHOLE_TIMELINE
        if timeline == SIM_TIME
        else rrb.VisibleTimeRange(
            timeline,
            start=rrb.TimeRangeBoundary.infinite(),
            end=rrb.TimeRangeBoundary.infinite(),
        )
    )
    legend = (
        rrb.PlotLegend(corner=rrb.Corner2D.LeftTop, visible=True)
        if series <= LEGEND_MAX_SERIES
        else rrb.PlotLegend(visible=False)
    )
    where: dict[str, object] = {"origin": origin} if origin is not None else {}
    if contents is not None:
        where["contents"] = list(contents)
    return rrb.TimeSeriesView(
        name=name,
        plot_legend=legend,
        time_ranges=[whole],
        **where,  # type: ignore[arg-type]
    )


def text_log(name: str, contents: Sequence[str], timeline: str = SIM_TIME) -> rrb.TextLogView:
    """A text log with the columns that fit beside the plots: ``timeline``, entity, text."""
    return rrb.TextLogView(
        name=name,
        contents=list(contents),
        columns=rrb.TextLogColumns(
            # Rerun's own log_time / log_tick columns take the width the text needs
            timeline_columns=[
                TimelineColumn(timeline),
                *(TimelineColumn(t, visible=False) for t in OTHER_TIMELINES if t != timeline),
            ],
            text_log_columns=[
                TextLogColumn("entitypath"),
                TextLogColumn("loglevel", visible=False),
                TextLogColumn("body"),
            ],
        ),
    )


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
        plot("TCP position [m]", origin="plots/tcp_pos_m", series=3),
        row_shares=[4, 1],
    )
    right = rrb.Vertical(
        plot("glove angles [deg]", origin="glove/angles_deg", series=22),
        plot("button, fresh gesture", contents=["glove/button", "spotting/fresh"], series=2),
        plot("net 1 (gestures)", origin="spotting/net1", series=MANY),
        plot("net 2 (non-gestures)", origin="spotting/net2", series=MANY),
        text_log("gesture · command · status · grip", TEXT_ENTITIES),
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
                    plot(
                        "x1, x3, x10 [deg] (Fig. 3)",
                        origin=f"{prefix}/glove/fig3",
                        series=3,
                        timeline=SAMPLE,
                    ),
                    plot(
                        "22 angles [deg]",
                        origin=f"{prefix}/glove/angles_deg",
                        series=22,
                        timeline=SAMPLE,
                    ),
                    plot("truth phase", origin=f"{prefix}/truth/phase", series=1, timeline=SAMPLE),
                    row_shares=[2, 2, 1],
                ),
                rrb.Vertical(
                    plot("net 1", origin=f"{prefix}/spotting/net1", series=MANY, timeline=SAMPLE),
                    plot("net 2", origin=f"{prefix}/spotting/net2", series=MANY, timeline=SAMPLE),
                    text_log(
                        "truth · spots · errors",
                        [
                            f"{prefix}/truth/label",
                            f"{prefix}/spotting/gesture",
                            f"{prefix}/errors",
                        ],
                        timeline=SAMPLE,
                    ),
                    row_shares=[2, 1, 2],
                ),
                name=prefix.replace("/", " · "),
            )
        )
    return rrb.Blueprint(rrb.Tabs(*tabs), *_panels(SAMPLE))


def _panels(timeline: str) -> tuple[rrb.BlueprintPanel, rrb.SelectionPanel, rrb.TimePanel]:
    """Side panels folded away, the time panel a bar on ``timeline`` that follows the latest
    data (a finished file opens at its end, not replayed from t = 0): the views get the room."""
    return (
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=timeline, state="collapsed", play_state="following"),
    )
