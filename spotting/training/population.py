"""The population spotter: trained once on many simulated users, the starting point of enrollment.

Every population user demonstrates every gesture ``demos`` times (the paper's protocol, fewer
repetitions). The gesture means of all users are averaged into the reference r_g; each user's
readings are then mapped onto it with their own :class:`~spotting.training.enrollment.SensorMap`
(fitted on all their holds), and one spotter is trained on the mapped sessions of everybody. The
reference goes into the model's ``meta["enrollment"]``, where :func:`enrollment.enroll` finds it.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from glove.io.recording import Recording
from spotting.config import SpotterConfig
from spotting.errors import TrainingDataError
from spotting.spotter import Spotter
from spotting.training.enrollment import DEFAULT_RIDGE, fit_sensor_map, hold_means
from spotting.training.pipeline import train_spotter

if TYPE_CHECKING:
    from glove.sim.config import SimConfig

log = logging.getLogger(__name__)


def simulate_population(
    gestures: Sequence[str],
    *,
    n_users: int = 12,
    demos: int = 5,
    seed: int = 1000,
    sim: SimConfig | None = None,
    free_moves: int = 0,
) -> list[Recording]:
    """One demonstration session per simulated user (``demos`` per gesture), users and sessions
    drawn from ``seed`` (ids from 1000 on, so they never collide with an experiment's users); with
    ``free_moves`` > 0 also a session of that many random gesture-to-gesture moves per user, whose
    transitions become net 1's negatives (the demonstrations only go from and back to rest)."""
    from glove.sim import scripts, simulated

    if isinstance(n_users, bool) or not isinstance(n_users, int) or n_users < 2:
        raise TrainingDataError(f"population: n_users must be an integer >= 2, got {n_users!r}")
    users = simulated.make_users(
        n_users, np.random.default_rng([seed, 0xB0B]), config=sim, first_id=1000
    )
    out = []
    for u, user in enumerate(users):
        rng = np.random.default_rng([seed, u, 0])
        script = scripts.training_demonstrations(tuple(gestures), reps=demos, rng=rng)
        out.append(
            simulated.simulate_session(
                script,
                user,
                seed=int(np.random.SeedSequence([seed, u, 1]).generate_state(1)[0]),
                config=sim,
            )
        )
        if free_moves:
            moves = scripts.random_sequence(tuple(gestures), free_moves, rng)
            out.append(
                simulated.simulate_session(
                    moves,
                    user,
                    seed=int(np.random.SeedSequence([seed, u, 2]).generate_state(1)[0]),
                    config=sim,
                )
            )
    return out


def train_population(
    sessions: Sequence[Recording],
    config: SpotterConfig,
    gestures: Sequence[str],
    *,
    ridge: float = DEFAULT_RIDGE,
) -> Spotter:
    """Train the population spotter on ``sessions`` (one or more per user; each session holds one
    user, told apart by the recordings' ``user`` ids)."""
    t0 = time.perf_counter()
    gestures = tuple(gestures)
    owners = [int(np.asarray(s.user)[0]) if len(s) else -1 for s in sessions]  # one user each
    by_user: dict[int, list[Recording]] = {}
    for s, o in zip(sessions, owners, strict=True):
        by_user.setdefault(o, []).append(s)
    per_user = {o: hold_means(recs, gestures) for o, recs in by_user.items()}
    for o, m in per_user.items():
        missing = [g for g in gestures if g not in m]
        if missing:
            raise TrainingDataError(f"population user {o}: no hold of {', '.join(missing)}")
    reference = {g: np.mean([m[g] for m in per_user.values()], axis=0) for g in gestures}
    maps = {o: fit_sensor_map(m, reference, ridge=ridge) for o, m in per_user.items()}
    mapped = [maps[o].apply_to_recording(s) for s, o in zip(sessions, owners, strict=True)]
    spotter, summary = train_spotter(mapped, config, gestures=gestures)
    spotter.meta["enrollment"] = {
        "hold_means_deg": {g: reference[g].tolist() for g in gestures},
        "ridge": ridge,
        "population_sessions": len(sessions),
        "population_users": len(by_user),
    }
    log.info(
        "population spotter: %d sessions, %d net-1 patterns, %.1f s",
        len(sessions),
        summary.n_patterns_net1,
        time.perf_counter() - t0,
    )
    return spotter
