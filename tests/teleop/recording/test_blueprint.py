"""The layouts a recording opens with: a finished file opens as a whole session (the time panel
follows the latest data, every plot spans its whole time line), legends only where they fit, and
text logs without the columns that push the text out of view."""

from __future__ import annotations

from collections.abc import Iterator

import rerun.blueprint as rrb

from teleop.recording.blueprint import LEGEND_MAX_SERIES, cell_blueprint, experiment_blueprint


def _views(node: object) -> Iterator[object]:
    if isinstance(node, rrb.Container):
        for child in node.contents:
            yield from _views(child)
    else:
        yield node


def _legend_visible(view: rrb.TimeSeriesView) -> bool:
    return bool(view.properties["PlotLegend"].visible.as_arrow_array().to_pylist()[0])


INFINITE = 3
"""The type code of an unbounded end in Rerun's ``TimeRangeBoundary`` union."""


def _ranges(view: rrb.TimeSeriesView) -> list[tuple[str, int, int]]:
    """(timeline, start kind, end kind) of each visible time range."""
    arr = view.properties["VisibleTimeRanges"].ranges.as_arrow_array()
    rng = arr.field("range")
    starts = rng.field("start").type_codes.to_pylist()
    ends = rng.field("end").type_codes.to_pylist()
    return list(zip(arr.field("timeline").to_pylist(), starts, ends, strict=True))


def test_a_session_opens_following_the_latest_data_on_sim_time():
    panel = cell_blueprint().time_panel
    assert panel is not None
    assert panel.timeline == "sim_time" and panel.play_state == "following"
    assert experiment_blueprint(["ours/user1"]).time_panel.timeline == "sample"


def test_every_plot_spans_its_whole_time_line():
    for bp, timeline in ((cell_blueprint(), "sim_time"), (experiment_blueprint(["a"]), "sample")):
        plots = [v for v in _views(bp.root_container) if isinstance(v, rrb.TimeSeriesView)]
        assert len(plots) >= 5
        for view in plots:
            # both ends unbounded: the whole recording, wherever the cursor is
            assert _ranges(view) == [(timeline, INFINITE, INFINITE)], view.name


def test_busy_plots_hide_their_legend_small_ones_keep_it_in_a_corner():
    views = {v.name: v for v in _views(cell_blueprint().root_container)}
    assert not _legend_visible(views["glove angles [deg]"])  # 22 names would cover the plot
    assert not _legend_visible(views["net 1 (gestures)"])
    assert _legend_visible(views["TCP position [m]"])
    assert _legend_visible(views["button, fresh gesture"])
    assert 3 <= LEGEND_MAX_SERIES < 22


def test_text_logs_show_time_entity_and_text_only():
    views = [v for v in _views(cell_blueprint().root_container) if isinstance(v, rrb.TextLogView)]
    (log,) = views
    cols = log.properties["TextLogColumns"]
    timelines = cols.timeline_columns.as_arrow_array().to_pylist()
    assert [t["timeline"] for t in timelines if t["visible"]] == ["sim_time"]
    assert {"log_time", "log_tick"} <= {t["timeline"] for t in timelines if not t["visible"]}
    kinds = cols.text_log_columns.as_arrow_array().to_pylist()
    # kinds: 1 entity path, 2 log level, 3 body
    assert [k["kind"] for k in kinds if k["visible"]] == [1, 3]
