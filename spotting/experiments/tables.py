"""The reproduction's outputs: Tables II and III as text, and the ``reproduce --json`` document."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from spotting.evaluation.stream_metrics import StreamMetrics
from spotting.experiments.calibration import CALIBRATED_SIM_OVERRIDES
from spotting.experiments.paper_tests import CONFIG_NAMES, PAPER_READING
from spotting.experiments.paper_values import PaperTest
from spotting.experiments.results import TestResult
from spotting.experiments.settings import ExperimentSettings


def results_to_json(
    results: Mapping[int, TestResult],
    settings: ExperimentSettings | None = None,
    *,
    wall_time_s: float | None = None,
) -> dict[str, Any]:
    """The ``reproduce --json`` document: ``{"tests": {"1": {...}, ...}, "settings": {...}}``."""
    doc: dict[str, Any] = {"tests": {str(n): r.to_dict() for n, r in sorted(results.items())}}
    if settings is not None:
        sim = settings.sim
        doc["settings"] = {
            "reps": settings.reps,
            "users": settings.users,
            "train_reps": settings.train_reps,
            "seed": settings.seed,
            "sim": sim.to_dict()
            if sim is not None
            else {"calibrated_overrides": dict(CALIBRATED_SIM_OVERRIDES)},
            "spotter_overrides": [list(i) for i in settings.spotter_overrides],
        }
    if wall_time_s is not None:
        doc["wall_time_s"] = wall_time_s
    return doc


def _fmt(v: float | None, digits: int = 1) -> str:
    """``v`` with ``digits`` decimals; a dash for no value."""
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    return f"{v:.{digits}f}"


def _columns(results: Mapping[int, TestResult]) -> list[str]:
    """The configurations to print, in :data:`CONFIG_NAMES` order; ``paper`` is left out when the
    reading it is (:data:`PAPER_READING`) is printed too (the same run)."""
    names = [c for c in CONFIG_NAMES if any(c in r.results for r in results.values())]
    if "paper" in names and PAPER_READING in names:
        names.remove("paper")
    return names


def format_test4_time(results: Mapping[int, TestResult]) -> str:
    """One line: each configuration's Test 4 computational time (wall and CPU) beside the paper's
    (140 min)."""
    r = results.get(4)
    reported = None if r is None else r.spec.paper.computational_time_s
    if r is None or not r.results or reported is None:
        return ""
    parts = []
    for c in _columns(results):
        if c in r.results:
            s = r.results[c].computational_time_s
            cpu = r.results[c].computational_cpu_s
            parts.append(
                f"{c} {s:.1f} s (CPU {cpu:.1f} s, {reported / max(1e-9, cpu):.0f}x faster)"
            )
    return (
        f"Test 4 computational time per user's spotter: {'; '.join(parts)}; "
        f"the paper: {reported / 60:.0f} min on a Core 2 Duo"
    )


def format_table_ii(results: Mapping[int, TestResult]) -> str:
    """Table II: training time (simulated demonstration), computational time (measured training)."""
    names = _columns(results)
    head = ["test", "setup"]
    head += ["reported train [s]", "reported comp [s]"]
    for c in names:
        head += [f"{c} train [s]", f"{c} comp [s]"]
    rows: list[list[str] | None] = []
    for n, r in sorted(results.items()):
        row = [
            str(n),
            r.spec.description,
            _fmt(r.spec.paper.training_time_s),
            _fmt(r.spec.paper.computational_time_s),
        ]
        for c in names:
            cr = r.results.get(c)
            row += [
                _fmt(cr.training_time_s) if cr else "",
                _fmt(cr.computational_time_s, 2) if cr else "",
            ]
        rows.append(row)
    return _grid(
        "Table II: training time (simulated demonstration) and computational time "
        "(training, measured)",
        head,
        rows,
    )


def format_table_iii(results: Mapping[int, TestResult]) -> str:
    """Table III: RR per gesture [%] and mean, reported | each configuration for every test."""
    names = _columns(results)
    gestures: list[str] = []
    for r in results.values():
        gestures += [g for g in r.gestures if g not in gestures]
    head = ["gesture"]
    for n in sorted(results):
        head += [f"T{n} rep."] + [f"T{n} {c}" for c in names]
    rows: list[list[str] | None] = []
    for g in gestures:
        row = [g]
        for _n, r in sorted(results.items()):
            if g not in r.gestures:
                row += [""] * (1 + len(names))
                continue
            row.append(_fmt(r.spec.paper.rr_of(g)))
            row += [
                _fmt(r.results[c].metrics.per_gesture[g].rr_pct) if c in r.results else ""
                for c in names
            ]
        rows.append(row)
    summary: list[tuple[str, Callable[[StreamMetrics], str], Callable[[PaperTest], str]]] = [
        ("mean", lambda m: _fmt(m.mean_rr_pct, 2), lambda p: _fmt(p.mean_rr_pct)),
        ("trial", lambda m: _fmt(m.mean_trial_rr_pct, 2), lambda p: "–"),
        ("subst.", lambda m: str(m.substitutions), lambda p: "–"),
        ("insert.", lambda m: str(m.n_insertions), lambda p: "–"),
        ("delet.", lambda m: str(m.deletions), lambda p: "–"),
        ("ins/1000", lambda m: _fmt(m.insertions_per_1000, 2), lambda p: "–"),
        ("false/h", lambda m: _fmt(m.false_commands_per_hour, 1), lambda p: "–"),
        ("lat. ms", lambda m: _fmt(m.latency_summary_ms()["mean"], 0), lambda p: "–"),
        ("lat. p95", lambda m: _fmt(m.latency_summary_ms()["p95"], 0), lambda p: "–"),
    ]
    rows.append(None)
    for label, fm, fp in summary:
        row = [label]
        for _n, r in sorted(results.items()):
            row.append(fp(r.spec.paper))
            row += [fm(r.results[c].metrics) if c in r.results else "" for c in names]
        rows.append(row)
    return _grid(
        "Table III: recognition rate RR per gesture [%] (rep. = reported by the paper; "
        "trial = mean RR "
        "with insertions charged to the gesture approached)",
        head,
        rows,
    )


def _grid(title: str, head: list[str], rows: list[list[str] | None]) -> str:
    """A plain-text table: first column left-aligned, the rest right-aligned; ``None`` rows are
    rules."""
    widths = [len(h) for h in head]
    for row in rows:
        if row is not None:
            widths = [max(w, len(c)) for w, c in zip(widths, row, strict=True)]

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        )

    rule = "-" * len(line(head))
    out = [title, line(head), rule]
    for row in rows:
        out.append(rule if row is None else line(row))
    return "\n".join(out)
