"""Scoring a spotter: stream metrics on labelled recordings, static metrics on snapshots."""

from spotting.evaluation.events import GestureScore, HoldOutcome, Insertion, Outcome
from spotting.evaluation.static_metrics import StaticMetrics, static_metrics
from spotting.evaluation.stream_metrics import StreamMetrics, stream_metrics

__all__ = [
    "GestureScore",
    "HoldOutcome",
    "Insertion",
    "Outcome",
    "StaticMetrics",
    "StreamMetrics",
    "static_metrics",
    "stream_metrics",
]
