"""``ExperimentSettings``: how much data a reproduction simulates, and the seeds derived from it."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from glove.sim.config import SimConfig
from spotting.config import SpotterConfig
from spotting.errors import SpottingError
from spotting.experiments.paper_tests import CONFIG_NAMES


@dataclass(frozen=True)
class ExperimentSettings:
    """How much data a reproduction simulates.

    Attributes:
        reps: repetitions of the test sequence per user (the paper: 100).
        users: simulated users.
        train_reps: demonstrations per gesture for training (the paper: 20).
        seed: the master seed; every user, session and network seed derives from it
            (:func:`derive_seed`).
        sim: the simulator configuration (default:
            :func:`spotting.experiments.calibration.calibrated_sim`).
        spotter_overrides: ``(config, field, value)`` triples that change one
            :class:`~spotting.config.SpotterConfig` field of one configuration (e.g.
            ``("paper", "alpha", 1.0)``), for sensitivity studies.
    """

    reps: int = 100
    users: int = 1
    train_reps: int = 20
    seed: int = 0
    sim: SimConfig | None = None
    spotter_overrides: tuple[tuple[str, str, Any], ...] = ()

    def __post_init__(self) -> None:
        fields = {f.name for f in dataclasses.fields(SpotterConfig)}
        for item in self.spotter_overrides:
            if len(item) != 3:
                raise SpottingError(
                    "ExperimentSettings: a spotter override is (config, field, value), "
                    f"got {item!r}"
                )
            config, field_name, _value = item
            if config not in CONFIG_NAMES:
                raise SpottingError(
                    f"spotter override {config}.{field_name}: unknown configuration {config!r}; "
                    f"expected one of {', '.join(CONFIG_NAMES)}"
                )
            if field_name not in fields:
                raise SpottingError(
                    f"spotter override {config}.{field_name}: SpotterConfig has no field "
                    f"{field_name!r}; "
                    f"valid fields: {', '.join(sorted(fields))}"
                )
            try:  # fail here, naming the override, rather than later inside a worker process
                dataclasses.replace(SpotterConfig(), **{field_name: _value})
            except SpottingError as exc:
                raise SpottingError(f"spotter override {config}.{field_name}: {exc}") from None
        object.__setattr__(
            self, "spotter_overrides", tuple(tuple(i) for i in self.spotter_overrides)
        )
        for name in ("reps", "users", "train_reps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise SpottingError(
                    f"ExperimentSettings: {name} must be a positive integer, got {v!r}"
                )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SpottingError(
                f"ExperimentSettings: seed must be a non-negative integer, got {self.seed!r}"
            )


def derive_seed(*parts: int) -> int:
    """A 32-bit seed derived from ``parts`` (stable across runs and platforms)."""
    return int(np.random.SeedSequence(list(parts)).generate_state(1)[0])
