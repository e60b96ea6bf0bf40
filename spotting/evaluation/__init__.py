"""Scoring a spotter: stream metrics on labelled recordings, static metrics on snapshots."""

from spotting.evaluation.events import GestureScore, HoldOutcome, Insertion, Outcome
from spotting.evaluation.static_metrics import StaticMetrics, static_metrics
from spotting.evaluation.stream_metrics import StreamMetrics, stream_metrics
from spotting.evaluation.trace import ErrorEvent, ErrorKind, StreamTrace, error_events

__all__ = [
    "ErrorEvent",
    "ErrorKind",
    "GestureScore",
    "HoldOutcome",
    "Insertion",
    "Outcome",
    "StaticMetrics",
    "StreamMetrics",
    "StreamTrace",
    "error_events",
    "static_metrics",
    "stream_metrics",
]
