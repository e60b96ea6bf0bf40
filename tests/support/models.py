"""Small trained spotters the command-line tests share."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def g1_g2_model(path: Path) -> Path:
    """A spotter trained on G1 and G2 of simulated user 1 (6 demonstrations each, 100 epochs),
    saved at ``path``: enough to turn a simulated G2 (X+) then G1 (STOP) into those commands."""
    from glove.sim.scripts import training_demonstrations
    from glove.sim.simulated import population, simulate_session
    from spotting.config import SpotterConfig
    from spotting.training.pipeline import train_spotter

    user = population([1], seed=0)[0]
    demos = simulate_session(
        training_demonstrations(("G1", "G2"), reps=6, rng=np.random.default_rng(1)), user, seed=1
    )
    spotter, _ = train_spotter([demos], SpotterConfig.ours(epochs=100))
    return spotter.save(path)
