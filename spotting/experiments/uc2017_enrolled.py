"""UC2017 leave-one-user-out with enrollment: ``ours`` adapted with k labelled snapshots per class.

For every held-out user u and every k: ``k`` snapshots of every class of u are drawn (seeded) as
the enrollment data; they join the training users' snapshots, replicated so that together they
weigh ``enroll_weight`` times one average training user's share of that class, and the ``ours``
ensemble of :mod:`spotting.experiments.uc2017_louo` (per-user standardisation from u's unlabelled
snapshots, iRprop+ with weight decay and a noisy copy, outputs averaged) is trained on the lot. It
is scored, 24-way, on u's **other** snapshots only (the enrollment ones are excluded). A user with
no more than k snapshots of some class is skipped for that k (UC2017's user 6 has 5 per class).

Command line::

    python -m spotting.experiments.uc2017_enrolled --ks 1 3 5 [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from glove.datasets.uc2017 import UC2017Data, load_uc2017
from spotting.blas_threads import blas_threads
from spotting.errors import TrainingDataError
from spotting.experiments.jobs import check_jobs, run_jobs
from spotting.experiments.uc2017_louo import (
    LouoSettings,
    Progress,
    ours_ensemble,
    per_user_standardise,
)
from spotting.features import Scaler

log = logging.getLogger(__name__)

ENROLL_WEIGHT = 1.0
"""The enrollment snapshots of a class weigh this many average training users of that class."""


def enrollment_rows(
    gesture: np.ndarray, rows: np.ndarray, k: int, rng: np.random.Generator
) -> np.ndarray | None:
    """``k`` of ``rows`` per class (drawn with ``rng``), or ``None`` when a class has ≤ k rows."""
    picks = []
    for c in np.unique(gesture[rows]):
        of_c = rows[gesture[rows] == c]
        if of_c.size <= k:
            return None
        picks.append(rng.choice(of_c, size=k, replace=False))
    return np.sort(np.concatenate(picks))


@dataclass(frozen=True)
class EnrolledFit:
    """One job's outcome: user ``user`` held out, ``k`` of its snapshots per class enrolled.

    ``skipped``: the user has no more than ``k`` snapshots of some class (nothing trained);
    otherwise ``correct`` of its ``n`` other snapshots were right, 24-way. ``seconds``: the job's
    wall time.
    """

    k_index: int
    user_index: int
    k: int
    user: int
    skipped: bool
    correct: int = 0
    n: int = 0
    seconds: float = 0.0


def enrolled_job(
    data: UC2017Data,
    settings: LouoSettings,
    k: int,
    k_index: int,
    user_index: int,
    enroll_weight: float = ENROLL_WEIGHT,
) -> EnrolledFit:
    """One job of :func:`evaluate_louo_enrolled` (also the worker function): user
    ``data.users[user_index]`` held out with ``k`` of its snapshots per class enrolled; its seeds
    are (seed, user, k)."""
    t0 = time.perf_counter()
    with blas_threads(1):
        users = data.users
        u = users[user_index]
        gesture = data.gesture.astype(np.int64)
        classes = np.arange(1, 25)
        rows_u = np.flatnonzero(data.user == u)
        rng = np.random.default_rng([settings.seed, int(u), int(k)])
        enr = enrollment_rows(gesture, rows_u, int(k), rng)
        if enr is None:
            return EnrolledFit(k_index, user_index, int(k), int(u), skipped=True)
        z = per_user_standardise(data.raw.astype(np.float64), data.user)
        feats = np.concatenate([z, z], axis=1)  # snapshots: x(t−n) := x(t), as uc2017_louo
        test = np.setdiff1d(rows_u, enr)
        train = np.flatnonzero(data.user != u)
        share = train.size / (len(users) - 1) / classes.size  # one user, one class
        reps = max(1, int(round(enroll_weight * share / k)))
        tr = np.concatenate([train, np.repeat(enr, reps)])
        scaler = Scaler.fit(feats[tr])
        t_tr = (gesture[tr][:, None] == classes[None, :]).astype(np.float64)
        y = ours_ensemble(
            scaler.transform(feats[tr]),
            t_tr,
            scaler.transform(feats[test]),
            settings,
            (settings.seed, int(u), int(k)),
        )
        ok = int(np.sum(classes[y.argmax(1)] == gesture[test]))
    return EnrolledFit(
        k_index,
        user_index,
        int(k),
        int(u),
        skipped=False,
        correct=ok,
        n=int(test.size),
        seconds=time.perf_counter() - t0,
    )


def evaluate_louo_enrolled(
    data: UC2017Data,
    ks: Sequence[int] = (1, 3, 5),
    settings: LouoSettings | None = None,
    *,
    enroll_weight: float = ENROLL_WEIGHT,
    progress: Progress | None = None,
    jobs: int = 1,
    backend: str = "process",
    ray_address: str | None = None,
) -> dict:
    """``{"enrolled": {k: {"accuracy", "per_user"}}, "details": {...}}`` (percent).

    Every (k, held-out user) is one job (:func:`enrolled_job`), run as
    :func:`~spotting.experiments.uc2017_louo.evaluate_louo` runs its jobs (``jobs``, ``backend``,
    ``ray_address``); the figures do not depend on them. ``details.seconds`` is the **sum of the
    jobs' wall times** (the compute time, whatever ``jobs`` is; not the elapsed time of the call).
    ``progress(message)`` is called once per finished job, skipped ones included.

    Raises:
        SpottingError: bad ``jobs`` or ``backend``.
        TrainingDataError: fewer than 2 users.
    """
    settings = settings if settings is not None else LouoSettings()
    check_jobs(jobs, backend, "evaluate_louo_enrolled")
    users = data.users
    if len(users) < 2:
        raise TrainingDataError(f"leave-one-user-out needs at least 2 users, got {len(users)}")
    work = [
        (data, settings, int(k), j, i, enroll_weight)
        for j, k in enumerate(ks)
        for i in range(len(users))
    ]
    fits: dict[tuple[int, int], EnrolledFit] = {}
    for f in run_jobs(enrolled_job, work, jobs, backend, ray_address, who="evaluate_louo_enrolled"):
        fits[f.k_index, f.user_index] = f
        note = "skipped" if f.skipped else f"{100.0 * f.correct / f.n:.1f} %"
        if not f.skipped:
            log.info("k=%d user %d: %s (%d scored)", f.k, f.user, note, f.n)
        if progress is not None:
            progress(f"ours k={f.k} user {f.user}: {note}")
    out: dict = {}
    skipped: dict[str, list[int]] = {}
    seconds = 0.0
    for j, k in enumerate(ks):
        correct = total = 0
        per_user: dict[str, float] = {}
        for i in range(len(users)):
            f = fits[j, i]
            seconds += f.seconds
            if f.skipped:
                skipped.setdefault(str(k), []).append(f.user)
                continue
            correct += f.correct
            total += f.n
            per_user[str(f.user)] = 100.0 * f.correct / f.n
        out[str(k)] = {
            "accuracy": 100.0 * correct / total if total else None,  # None: nobody scored
            "per_user": per_user,
        }
    details = {
        "method": (
            "ours adapted: the ours ensemble retrained with the test user's k labelled snapshots "
            f"per class (weight {enroll_weight} user), scored on the user's other snapshots"
        ),
        "skipped_users": skipped,
        "seconds": seconds,
        "settings": {
            k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()
        },
    }
    return {"enrolled": out, "details": details}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m spotting.experiments.uc2017_enrolled")
    ap.add_argument("--ks", type=int, nargs="+", default=[1, 3, 5])
    ap.add_argument("--csv", default=None)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    res = evaluate_louo_enrolled(load_uc2017(a.csv), a.ks)
    for k, r in res["enrolled"].items():
        print(f"k={k}: {r['accuracy']:.1f} %  per user {r['per_user']}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
