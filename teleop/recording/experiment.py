"""The experiments as Rerun recordings: scored test streams with their errors, on ``sample``.

:func:`write_experiment` writes one ``.rrd`` of one or several
:class:`~spotting.evaluation.trace.StreamTrace` (``reproduce --rrd DIR``: one file per test, a
stream per configuration and user; ``evaluate --rrd PATH``: a stream per data file), laid out by
:func:`teleop.recording.blueprint.experiment_blueprint`. Everything is sent as columns
(``send_columns``), so a 10 000-sample stream costs milliseconds.

Entities under each stream's prefix ``P`` (e.g. ``ours/user1``), on the time lines ``sample``
(the stream's sample index) and ``sim_time`` (its clock [s]):

===========================  =================================================================
``P/glove/angles_deg``       the 22 angles [deg]
``P/glove/fig3``             the paper's Fig. 3 sensors x1, x3, x10 [deg]
``P/glove/button``           button 0/1
``P/truth/label``            ``TextLog`` on every change: the true gesture and phase, e.g.
                             ``"G6 hold"``, ``"G5→G6 transition"``
``P/truth/phase``            the phase as a number (0 unknown, 1 hold, 2 transition, 3 rest)
``P/spotting/net1``, 2       both nets' outputs (net 2 only where it was consulted)
``P/spotting/gesture``       ``TextLog`` on every change of the reported gesture ("" for none)
``P/errors``                 ``TextLog``, one per error at the sample where the metrics count it
                             (level ``ERROR``; text from
                             :meth:`~spotting.evaluation.trace.ErrorEvent.describe`)
===========================  =================================================================
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from glove.io.recording import Phase
from glove.layout import CHANNEL_NAMES
from teleop.recording.blueprint import experiment_blueprint
from teleop.recording.errors import RecorderError
from teleop.recording.sinks import RecordingSinks
from teleop.recording.timelines import SAMPLE, SIM_TIME

if TYPE_CHECKING:  # pragma: no cover
    from glove.io.recording import Recording
    from spotting.evaluation.trace import StreamTrace

__all__ = ["FIG3_SENSORS", "stream_prefix", "write_experiment"]

FIG3_SENSORS = (1, 3, 10)
"""The sensors of the paper's Fig. 3 (1-based, the CyberGlove's numbering)."""


def stream_prefix(*parts: str | int) -> str:
    """An entity prefix from names, each escaped: ``("ours", "user1")`` → ``"ours/user1"``."""
    return "/".join(rr.escape_entity_path_part(str(p)) for p in parts)


def write_experiment(
    path: str | os.PathLike[str],
    streams: Mapping[str, StreamTrace],
    *,
    app_id: str = "glove-teleop-experiments",
    recording_id: str | None = None,
) -> Path:
    """Write ``streams`` (entity prefix → trace) to ``path``, atomically (``PATH.partial``).

    Raises:
        RecorderError: no streams, or the folder of ``path`` does not exist.
    """
    if not streams:
        raise RecorderError(f"recording {path}: no streams to write")
    sinks = RecordingSinks(
        path,
        app_id=app_id,
        recording_id=recording_id,
        blueprint=experiment_blueprint(list(streams)),
    )
    ok = False
    try:
        for prefix, trace in streams.items():
            _write_stream(sinks.rec, prefix, trace)
        ok = True
    finally:
        sinks.close(publish=ok)
    return Path(path)


def _write_stream(rec: rr.RecordingStream, prefix: str, trace: StreamTrace) -> None:
    r = trace.recording
    n = len(r)
    if n == 0:
        return
    seq = np.arange(n, dtype=np.int64)
    t = np.asarray(r.t, dtype=np.float64) - float(r.t[0])

    def send(entity: str, columns: rr.ComponentColumnList, rows: np.ndarray | None = None) -> None:
        i = seq if rows is None else rows
        rec.send_columns(
            f"{prefix}/{entity}",
            indexes=[
                rr.TimeColumn(SAMPLE, sequence=seq[i]),
                rr.TimeColumn(SIM_TIME, duration=t[i]),
            ],
            columns=columns,
        )

    def names(entity: str, labels: list[str]) -> None:
        rec.log(f"{prefix}/{entity}", rr.SeriesLines(names=labels), static=True)

    angles = np.asarray(r.angles, dtype=np.float64)
    names("glove/angles_deg", list(CHANNEL_NAMES))
    send("glove/angles_deg", rr.Scalars.columns(scalars=angles))
    cols = [k - 1 for k in FIG3_SENSORS]
    names("glove/fig3", [f"x{k} {CHANNEL_NAMES[k - 1]}" for k in FIG3_SENSORS])
    send("glove/fig3", rr.Scalars.columns(scalars=angles[:, cols]))
    names("glove/button", ["button"])
    send("glove/button", rr.Scalars.columns(scalars=np.asarray(r.button, np.float64)[:, None]))

    if r.has_truth:
        phase = np.asarray(r.phase, dtype=np.int64)
        names("truth/phase", ["phase"])
        send("truth/phase", rr.Scalars.columns(scalars=phase.astype(np.float64)[:, None]))
        rows, texts = _truth_changes(r)
        send("truth/label", rr.TextLog.columns(text=texts, level=["INFO"] * len(texts)), rows)

    names("spotting/net1", list(trace.gesture_classes))
    send("spotting/net1", rr.Scalars.columns(scalars=trace.net1))
    if trace.net2.shape[1]:
        ran = np.flatnonzero(~np.isnan(trace.net2).any(axis=1))
        if ran.size:
            names("spotting/net2", list(trace.nongesture_classes))
            send("spotting/net2", rr.Scalars.columns(scalars=trace.net2[ran]), ran)
    g = [x or "" for x in trace.gesture]
    change = np.flatnonzero([i == 0 or g[i] != g[i - 1] for i in range(n)])
    send(
        "spotting/gesture",
        rr.TextLog.columns(text=[g[i] for i in change], level=["INFO"] * change.size),
        change,
    )
    if trace.errors:
        at = np.array([e.index for e in trace.errors], dtype=np.int64)
        if at.min() < 0 or at.max() >= n:
            raise RecorderError(
                f"stream {prefix!r}: an error at sample {int(at.max())} outside its {n} samples"
            )
        texts = [e.describe() for e in trace.errors]
        send("errors", rr.TextLog.columns(text=texts, level=["ERROR"] * len(texts)), at)


def _truth_changes(r: Recording) -> tuple[np.ndarray, list[str]]:
    """Samples where the true (label, phase) changes, and what it became: ``"G6 hold"``, or for a
    transition the holds it joins, ``"G5→G6 transition"``."""
    label = np.asarray(r.label, dtype=np.int64)
    phase = np.asarray(r.phase, dtype=np.int64)
    brk = np.ones(len(label), dtype=bool)
    brk[1:] = (label[1:] != label[:-1]) | (phase[1:] != phase[:-1])
    rows = np.flatnonzero(brk)
    holds = [i for i in rows.tolist() if phase[i] == Phase.HOLD]
    texts = []
    for i in rows.tolist():
        if phase[i] == Phase.TRANSITION:
            k = bisect.bisect_left(holds, i)
            a = r.label_of(holds[k - 1]) if k > 0 else "start"
            b = r.label_of(holds[k]) if k < len(holds) else "end"
            texts.append(f"{a}→{b} transition")
        elif phase[i] == Phase.HOLD:
            texts.append(f"{r.label_of(i)} hold")
        else:  # rest or unknown, with the label when there is one
            texts.append(
                " ".join(x for x in (r.label_of(i), Phase(int(phase[i])).name.lower()) if x)
            )
    return rows, texts
