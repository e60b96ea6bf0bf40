"""The enrollment curve: RR and insertions of an enrolled population spotter against ``k``.

Protocol: one population spotter per feature lag (Test 1: n = 1, Test 2: n = 3), trained by
:func:`build_population_model` on simulated users of their own seed (never an evaluation user).
For every evaluation seed and user, :func:`~spotting.experiments.user_data.make_user_data`
simulates the user's 20-demonstrations session and the paper's test stream; the population
spotter is enrolled from the first ``k`` demonstrations of every gesture of that session (k = 0:
the population spotter as it is) and scored on the test stream with
:func:`~spotting.evaluation.stream_metrics.stream_metrics`.

Command line (the figures of the report)::

    python -m spotting.experiments.enrollment_study curve --seeds 1 2 --users 3 --reps 20
    python -m spotting.experiments.enrollment_study build --n-lag 3 --out population.npz
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

from spotting import experiments as runner  # the paper's tests, settings and user data
from spotting.evaluation import StreamMetrics, stream_metrics
from spotting.spotter import Spotter
from spotting.training.enrollment import enroll
from spotting.training.population import simulate_population, train_population

log = logging.getLogger(__name__)

KS = (0, 1, 3, 5, 20)
"""The demonstrations per gesture of the curve (20: the paper's per-user training data)."""

POPULATION_USERS = 12
POPULATION_DEMOS = 5
POPULATION_SEED = 1000
POPULATION_FREE_MOVES = 120
"""Random gesture-to-gesture moves per population user (their transitions: net 1's negatives).

Tuned on seed 0 only (3 users, 20 repetitions, k = 1; mean RR / insertions per 1 000):
0 moves: Test 2 99.83 / 8.3 (the demonstrations go from and back to rest only, so net 1 never
learns a gesture-to-gesture transition); 30: Tests 1 and 2 99.67 / 0.0 each; 60: Test 2 99.67 /
0.0; 120: Tests 1 and 2 99.83 / 0.0 each (population build 11-18 s on the loaded machine).
"""


ENROLLMENT_MEASURED = {
    "patterns_per_hold": 3,
    "accept_threshold": 0.3,
    "stillness_window": 0,
    "min_active_k": 12,
}
"""The settings of ``ours`` the enrollment curve was measured with, kept for the population model:
the stillness gate came later, and its threshold, fitted on the population's mapped holds, is not
yet measured against an enrolled user's own speeds; the filter stays at the k = 12 it was measured
with (``ours`` went to 8 together with its 10-sample gate, which this model does not have)."""


def population_config(n_lag: int, *, seed: int = 0):
    """``ours`` (the spotter of the reproduction) with feature lag ``n_lag`` and
    :data:`ENROLLMENT_MEASURED`."""
    spec = runner.TESTS[1 if n_lag == 1 else 2]
    cfg = runner.spotter_config(spec, "ours", seed=seed)
    return cfg.replace(n_lag=n_lag, **ENROLLMENT_MEASURED)


def build_population_model(
    n_lag: int = 3,
    *,
    n_users: int = POPULATION_USERS,
    demos: int = POPULATION_DEMOS,
    seed: int = POPULATION_SEED,
    free_moves: int = POPULATION_FREE_MOVES,
    overrides: dict | None = None,
) -> Spotter:
    """The population spotter of the ten paper gestures, on the calibrated simulator.

    Args:
        overrides: SpotterConfig fields set over :func:`population_config` (e.g. the demo's
            stillness gate).
    """
    gestures = runner.gestures_of("paper")
    sessions = simulate_population(
        gestures,
        n_users=n_users,
        demos=demos,
        seed=seed,
        sim=runner.calibrated_sim(),
        free_moves=free_moves,
    )
    config = population_config(n_lag, seed=seed).replace(**(overrides or {}))
    return train_population(sessions, config, gestures)


@dataclass(frozen=True)
class CurvePoint:
    """One (test, k) cell: metrics pooled over every evaluation user."""

    test: int
    k: int
    metrics: StreamMetrics
    per_user_rr: dict[str, float]

    def to_dict(self) -> dict:
        m = self.metrics
        return {
            "test": self.test,
            "k": self.k,
            "mean_rr": m.mean_rr_pct,
            "insertions_per_1000": m.insertions_per_1000,
            "insertions": m.n_insertions,
            "deletions": m.deletions,
            "substitutions": m.substitutions,
            "occurrences": m.occurrences,
            "per_user_mean_rr": self.per_user_rr,
        }


def enrollment_curve(
    tests: Sequence[int] = (1, 2),
    ks: Sequence[int] = KS,
    *,
    seeds: Sequence[int] = (1,),
    users: int = 3,
    reps: int = 20,
    population: dict[int, Spotter] | None = None,
    free_moves: int = POPULATION_FREE_MOVES,
) -> list[CurvePoint]:
    """RR and insertions of the enrolled spotter for every test and ``k`` (see the module doc)."""
    gestures = runner.gestures_of("paper")
    population = dict(population or {})
    data = {
        s: runner.make_user_data("paper", runner.ExperimentSettings(reps=reps, users=users, seed=s))
        for s in seeds
    }
    out = []
    for test in tests:
        n_lag = runner.TESTS[test].n_lag
        if n_lag not in population:
            t0 = time.perf_counter()
            population[n_lag] = build_population_model(n_lag, free_moves=free_moves)
            log.info("population model n=%d: %.1f s", n_lag, time.perf_counter() - t0)
        pop = population[n_lag]
        for k in ks:
            parts, per_user = [], {}
            for s in seeds:
                for ud in data[s]:
                    sp = pop if k == 0 else enroll(pop, ud.train, k)[0]
                    m = stream_metrics(ud.test, sp.run(ud.test), gestures=gestures)
                    parts.append(m)
                    per_user[f"{s}/{ud.user_id}"] = m.mean_rr_pct
            point = CurvePoint(test, k, StreamMetrics.combine(parts), per_user)
            log.info(
                "test %d k=%d: RR %.2f %%, %.1f insertions per 1000",
                test,
                k,
                point.metrics.mean_rr_pct,
                point.metrics.insertions_per_1000,
            )
            out.append(point)
    return out


def format_curve(points: Sequence[CurvePoint]) -> str:
    lines = ["| test | k | mean RR % | insertions per 1 000 | deletions | substitutions |"]
    lines.append("| --- | --- | --- | --- | --- | --- |")
    for p in points:
        m = p.metrics
        lines.append(
            f"| {p.test} | {p.k} | {m.mean_rr_pct:.2f} | {m.insertions_per_1000:.1f} | "
            f"{m.deletions} | {m.substitutions} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m spotting.experiments.enrollment_study")
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="train and save a population spotter")
    b.add_argument("--n-lag", type=int, default=3)
    b.add_argument("--out", required=True)
    c = sub.add_parser("curve", help="the k curve on unseen simulated users")
    c.add_argument("--tests", type=int, nargs="+", default=[1, 2])
    c.add_argument("--ks", type=int, nargs="+", default=list(KS))
    c.add_argument("--seeds", type=int, nargs="+", default=[1])
    c.add_argument("--users", type=int, default=3)
    c.add_argument("--reps", type=int, default=20)
    c.add_argument("--json", default=None)
    c.add_argument("--free-moves", type=int, default=POPULATION_FREE_MOVES)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    if a.cmd == "build":
        t0 = time.perf_counter()
        path = build_population_model(a.n_lag).save(a.out)
        print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)")
        return 0
    pts = enrollment_curve(
        a.tests, a.ks, seeds=a.seeds, users=a.users, reps=a.reps, free_moves=a.free_moves
    )
    print(format_curve(pts))
    if a.json:
        with open(a.json, "w") as f:
            json.dump([p.to_dict() for p in pts], f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
