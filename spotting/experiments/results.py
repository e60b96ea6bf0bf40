"""What a reproduction returns: each configuration's result on a test, and each test's results."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from spotting.config import SpotterConfig
from spotting.evaluation.stream_metrics import StreamMetrics
from spotting.evaluation.trace import StreamTrace
from spotting.experiments.paper_tests import TestSpec


@dataclass(frozen=True, eq=False)
class ConfigResult:
    """One configuration's result on one test, pooled over the users.

    Attributes:
        name: ``"paper"`` or ``"ours"``.
        spotter_config: the :class:`~spotting.config.SpotterConfig` used.
        metrics: stream metrics pooled over users.
        per_user: user id → that user's stream metrics.
        training_time_s: mean simulated demonstration time of the training data per user [s]
            (Table II).
        computational_time_s: mean measured training time per user's spotter [s] (Table II).
        computational_cpu_s: the same as CPU time of the training process [s].
        spotting_us_per_sample: measured decision time per glove sample [µs].
        traces: user id → that user's scored test stream, sample by sample (only when
            :func:`~spotting.experiments.runner.run_experiments` ran with ``traces=True``).
    """

    name: str
    spotter_config: SpotterConfig
    metrics: StreamMetrics
    per_user: dict[int, StreamMetrics]
    training_time_s: float
    computational_time_s: float
    spotting_us_per_sample: float
    traces: dict[int, StreamTrace] = field(default_factory=dict)
    computational_cpu_s: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """This configuration's entry of the ``reproduce --json`` document."""
        m = self.metrics
        return {
            "mean_rr": m.mean_rr_pct,
            "per_gesture": {g: s.rr_pct for g, s in m.per_gesture.items()},
            "substitutions": m.substitutions,
            "insertions": m.n_insertions,
            "deletions": m.deletions,
            "computational_time_s": self.computational_time_s,
            "computational_cpu_s": self.computational_cpu_s,
            "training_time_s": self.training_time_s,
            "occurrences": m.occurrences,
            "mean_trial_rr": m.mean_trial_rr_pct,
            "per_gesture_trial_rr": {g: s.trial_rr_pct for g, s in m.per_gesture.items()},
            "insertions_per_1000": m.insertions_per_1000,
            "false_commands_per_hour": m.false_commands_per_hour,
            "spurious_switches": m.spurious_switches,
            "latency_ms": m.latency_summary_ms(),
            "spotting_us_per_sample": self.spotting_us_per_sample,
            "per_user_mean_rr": {str(u): um.mean_rr_pct for u, um in self.per_user.items()},
            "substitution_pairs": {
                f"{a}->{b}": n for (a, b), n in sorted(m.substitution_pairs().items())
            },
            "insertion_pairs": m.insertion_pairs(),
            "spotter_config": self.spotter_config.to_dict(),
        }


@dataclass(frozen=True, eq=False)
class TestResult:
    """One test: the spec, the gestures in table order, and each configuration's result."""

    spec: TestSpec
    gestures: tuple[str, ...]
    results: dict[str, ConfigResult] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """This test's entry of the ``reproduce --json`` document."""
        out: dict[str, Any] = {"paper_reported": self.spec.paper.to_dict(self.gestures)}
        for name, r in self.results.items():
            out[name] = r.to_dict()
        out["description"] = self.spec.description
        out["n_lag"] = self.spec.n_lag
        return out
