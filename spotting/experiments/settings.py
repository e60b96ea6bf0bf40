"""``ExperimentSettings``: how much data a reproduction simulates, and the seeds derived from it."""

from __future__ import annotations

import numpy as np

from spotting.experiment_settings import ExperimentSettings as ExperimentSettings


def derive_seed(*parts: int) -> int:
    """A 32-bit seed derived from ``parts`` (stable across runs and platforms)."""
    return int(np.random.SeedSequence(list(parts)).generate_state(1)[0])
