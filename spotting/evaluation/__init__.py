"""Scoring a spotter: stream metrics on labelled recordings, static metrics on snapshots."""

from spotting.evaluation.metrics import StaticMetrics, StreamMetrics, static_metrics, stream_metrics

__all__ = ["StaticMetrics", "StreamMetrics", "static_metrics", "stream_metrics"]
