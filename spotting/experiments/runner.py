"""The paper's Tests 1–4 on the simulated glove, for the ``paper`` and ``ours`` configurations.

Protocol (the paper's section III, as DESIGN §1 reads it), per test and per simulated user:

1. **Training data**: 20 demonstrations of every gesture of the test
   (``glove.sim.scripts.training_demonstrations``), simulated for that user. *Training time* (Table II)
   is the simulated demonstration time of that session (``meta["demonstration_time_s"]``), i.e. what
   the operator would spend demonstrating.
2. **Training**: one spotter per user (the paper's spotter is user-specific: the operator who
   demonstrates is the one who then works with it), trained by
   :func:`spotting.training.pipeline.train_spotter`. *Computational time* (Table II) is the wall-clock time
   of that training, measured here.
3. **Test**: the paper's sequence G8, G2, G3, G4, G5, G6, G7, G1, G9, G10 repeated ``reps`` times
   (Test 4: the 30-gesture sequence), simulated for the same user with a different seed, spotted
   sample by sample, and scored by :func:`spotting.evaluation.metrics.stream_metrics`. Table III is RR per
   gesture and mean, pooled over the users (every user performs every gesture equally often, so
   pooling equals averaging users).

The four tests (:data:`TESTS`):

====  ===========  =====  =========================================================================
test  gestures     n_lag  spotter (``paper`` configuration)
====  ===========  =====  =========================================================================
1     G1–G10       1      net 1 only
2     G1–G10       3      net 1 only
3     G1–G10       3      net 1 + net 2 with manual non-gestures (two in G5→G6, one in G6→G7)
4     G1–G30       3      net 1 only (the manual non-gestures are ten-gesture transitions)
====  ===========  =====  =========================================================================

``ours`` keeps each test's gestures and ``n_lag`` and uses :meth:`SpotterConfig.ours` with
:data:`OURS_OVERRIDES` for the rest: the minimum-active filter, automatic (random hand-shape)
non-gestures and the fast trainer, trained on the same demonstrations.

Tests 1–3 share their data (same gestures, same users, same seeds): they differ only in the spotter,
as in the paper, where the same setup was re-run with a different feature lag and with non-gestures.

The simulator's difficulty (:data:`CALIBRATED_SIM_OVERRIDES`, applied by :func:`calibrated_sim`) was
calibrated once so that ``paper`` lands within ±1.5 points of the paper's mean RR in every test; the
calibration is documented beside the constant and in the README ("Reproducing the paper").
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from glove.io.recording import Recording
from spotting.blas_threads import blas_threads
from spotting.config import NonGestures
from spotting.errors import SpottingError
from spotting.evaluation.metrics import StreamMetrics, stream_metrics
from spotting.experiments.paper_values import PAPER_TESTS, PaperTest

log = logging.getLogger(__name__)

MANUAL_TRANSITION_REPS = 5
"""Times the user performs G5, G6, G7 in a row, for Test 3's manual non-gesture picks."""

OURS_OVERRIDES: dict[str, object] = {
    "nongestures": NonGestures.RANDOM,
    "patterns_per_hold": 3,
    "negatives_per_transition": 1,
    "accept_threshold": 0.3,
    "min_active_k": 12,
}
"""Where ``ours`` departs from :meth:`SpotterConfig.ours`, measured on Test 2 with the calibrated
simulator (1 user, seed 0, 50 repetitions = 500 gestures; mean RR / insertions / deletions):

- the preset as it is: 99.0 % / 4 / 5; with these overrides: 99.8 % / 5 / 0.
- ``nongestures="random"``: on the demonstrations alone in-sample mining finds no false accepts
  ("net 1 accepted none of 31 593 movement samples"), so ``mined+random`` is ``random``; said
  explicitly here. (An earlier version of mining took the ends of every movement, still the
  neighbouring gesture, and net 2 vetoed every hold: RR 0 %; fixed in ``train_spotter``.)
- ``patterns_per_hold=3``, ``negatives_per_transition=1``: fewer, less redundant patterns; the
  trainer reaches a lower loss and fewer holds are rejected.
- ``accept_threshold=0.3``, ``min_active_k=12`` (180 ms): the filter removes short accepts while the
  hand passes near another gesture, the lower threshold recovers the holds the filter would lose (k
  8 / threshold 0.5: 99.2 % / 3 / 4; k 12 / 0.35: 99.4 % / 3 / 2; k 12 / 0.3: 99.8 % / 5 / 0).
- A free session of gesture-to-gesture moves as extra negatives was tried and dropped: fewer
  insertions (1 instead of 3) but more deletions (9 instead of 4).
"""

CONFIG_NAMES = ("paper", "ours")
"""The two spotter configurations every test runs."""

ProgressFn = Callable[[str], None]
"""``progress(note)``: called once per finished job (one user's spotter trained and scored)."""


@dataclass(frozen=True)
class TestSpec:
    """One of the paper's tests.

    Attributes:
        number: 1–4.
        gesture_set: ``"paper"`` (G1–G10) or ``"test4"`` (G1–G30).
        n_lag: the feature lag n of x(t−n).
        paper_nongestures: the ``nongestures`` setting of the ``paper`` configuration.
        description: one line for the tables.
    """

    number: int
    gesture_set: str
    n_lag: int
    paper_nongestures: NonGestures
    description: str

    @property
    def paper(self) -> PaperTest:
        return PAPER_TESTS[self.number]


TESTS: dict[int, TestSpec] = {
    1: TestSpec(1, "paper", 1, NonGestures.NONE, "10 gestures, n=1"),
    2: TestSpec(2, "paper", 3, NonGestures.NONE, "10 gestures, n=3"),
    3: TestSpec(3, "paper", 3, NonGestures.MANUAL, "10 gestures, n=3, manual non-gestures"),
    4: TestSpec(4, "test4", 3, NonGestures.NONE, "30 gestures, n=3"),
}


# The calibrated simulator difficulty: see _calibrated_sim() and the README.
CALIBRATED_SIM_OVERRIDES: dict[str, object] = {
    "within_user_scale": 2.6,
    "finger_timing_spread": 0.15,
    "user_finger_lag_std": 0.05,
    "finger_lag_bias": (0.2, 0.2, 0.0, 0.0, 0.0, 0.0),
}
"""SimConfig fields that differ from the simulator's defaults, found by the calibration (README).

Measured with ``paper`` on Test 1 (seed 0, 100 repetitions; 2 users unless said):

- defaults (3 users): RR 100.0 % (1.6 above the paper), 897 insertions, the weakest gestures
  G4/G7/G6 by trial RR, the G5→G6 transition producing G9/G3/G4 — not the paper's picture;
- ``within_user_scale`` 0.7 / 1.3 / 1.8 / 2.4 (1 user): RR 100.0 / 100.0 / 99.8 / 99.7 — hold
  recognition is robust to repetition spread; 2.6 is the first value that brings Test 1 into the
  band with margin;
- ``finger_timing_spread`` 0.5 → 0.15 and ``user_finger_lag_std`` 0.2 → 0.05: the default loose
  finger timing passes near some gesture in almost every transition (~300 insertions per 1 000
  gestures); 0.05 / 0.02 removes them all (trial RR = RR). 0.15 / 0.05 keeps transitions the paper's
  kind of error source;
- ``finger_lag_bias`` (thumb and index close 0.2 of a transition after the other fingers, in
  every user on top of their own random lag): RR 99.6 %, G6 the weakest gesture by trial RR (58 %),
  its errors G7 reported in the G5→G6 transition (72 of 85) — the paper's Fig. 2 explanation (the
  hand passes near G7 on its way from G5 to G6 when middle, ring and little close first).
"""


def calibrated_sim(**overrides: object):
    """The calibrated :class:`glove.sim.simulated.SimConfig`, with optional further ``overrides``."""
    from glove.sim.config import SimConfig

    fields = {f.name for f in dataclasses.fields(SimConfig)}
    values = {**CALIBRATED_SIM_OVERRIDES, **overrides}
    unknown = sorted(set(values) - fields)
    if unknown:
        raise SpottingError(
            f"unknown SimConfig field(s) {', '.join(unknown)}; "
            f"valid fields: {', '.join(sorted(fields))}"
        )
    return dataclasses.replace(SimConfig(), **values)


@dataclass(frozen=True)
class ExperimentSettings:
    """How much data a reproduction simulates.

    Attributes:
        reps: repetitions of the test sequence per user (the paper: 100). users: simulated users.
        train_reps: demonstrations per gesture for training (the paper: 20). seed: the master seed;
        every user, session and network seed derives from it. sim: the simulator configuration
        (default: :func:`calibrated_sim`). spotter_overrides: ``(config, field, value)``
        triples that change one :class:`~spotting.config.SpotterConfig` field of one
        configuration (e.g. ``("paper", "alpha", 1.0)``), for sensitivity studies.
    """

    reps: int = 100
    users: int = 1
    train_reps: int = 20
    seed: int = 0
    sim: object | None = None
    spotter_overrides: tuple[tuple[str, str, object], ...] = ()

    def __post_init__(self) -> None:
        from spotting.config import SpotterConfig

        fields = {f.name for f in dataclasses.fields(SpotterConfig)}
        for item in self.spotter_overrides:
            if len(item) != 3:
                raise SpottingError(
                    f"ExperimentSettings: a spotter override is (config, field, value), got {item!r}"
                )
            config, field_name, _value = item
            if config not in CONFIG_NAMES:
                raise SpottingError(
                    f"spotter override {config}.{field_name}: unknown configuration {config!r}; "
                    f"expected one of {', '.join(CONFIG_NAMES)}"
                )
            if field_name not in fields:
                raise SpottingError(
                    f"spotter override {config}.{field_name}: SpotterConfig has no field {field_name!r}; "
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


@dataclass(frozen=True, eq=False)
class UserData:
    """One simulated user's sessions for one gesture set.

    Attributes:
        user: the :class:`glove.sim.synthetic_user.SyntheticUser`.
        train: the 20-demonstrations-per-gesture session (each demonstration: hold, then rest).
        test: the test sequence session.
        transitions: a short session of the transitions the manual non-gestures are picked from
            (G5, G6, G7 performed in a row, :data:`MANUAL_TRANSITION_REPS` times): the paper's Test
            3 picks its non-gestures from the G5→G6 and G6→G7 transitions, which the demonstrations
            (each gesture from and back to rest) do not contain.
    """

    user: object
    train: Recording
    test: Recording
    transitions: Recording | None = None

    @property
    def user_id(self) -> int:
        return int(self.test.user[0]) if len(self.test) else 0


@dataclass(frozen=True, eq=False)
class ConfigResult:
    """One configuration's result on one test, pooled over the users.

    Attributes:
        name: ``"paper"`` or ``"ours"``. spotter_config: the
        :class:`~spotting.config.SpotterConfig` used. metrics: stream metrics pooled over
        users. per_user: user id → that user's stream metrics. training_time_s: mean simulated
        demonstration time of the training data per user [s] (Table II). computational_time_s: mean
        measured training time per user's spotter [s] (Table II). spotting_us_per_sample: measured
        decision time per glove sample [µs].
    """

    name: str
    spotter_config: object
    metrics: StreamMetrics
    per_user: dict[int, StreamMetrics]
    training_time_s: float
    computational_time_s: float
    spotting_us_per_sample: float

    def to_dict(self) -> dict:
        m = self.metrics
        return {
            "mean_rr": m.mean_rr_pct,
            "per_gesture": {g: s.rr_pct for g, s in m.per_gesture.items()},
            "substitutions": m.substitutions,
            "insertions": m.n_insertions,
            "deletions": m.deletions,
            "computational_time_s": self.computational_time_s,
            "training_time_s": self.training_time_s,
            "occurrences": m.occurrences,
            "mean_trial_rr": m.mean_trial_rr_pct,
            "per_gesture_trial_rr": {g: s.trial_rr_pct for g, s in m.per_gesture.items()},
            "insertions_per_1000": m.insertions_per_1000,
            "spurious_switches": m.spurious_switches,
            "latency_ms": m.latency_summary_ms(),
            "spotting_us_per_sample": self.spotting_us_per_sample,
            "per_user_mean_rr": {str(u): um.mean_rr_pct for u, um in self.per_user.items()},
            "substitution_pairs": {
                f"{a}->{b}": n for (a, b), n in sorted(m.substitution_pairs().items())
            },
            "insertion_pairs": m.insertion_pairs(),
            "spotter_config": _config_dict(self.spotter_config),
        }


@dataclass(frozen=True, eq=False)
class TestResult:
    """One test: the spec, the gestures in table order, and each configuration's result."""

    spec: TestSpec
    gestures: tuple[str, ...]
    results: dict[str, ConfigResult] = field(default_factory=dict)

    def to_dict(self) -> dict:
        out: dict = {"paper_reported": self.spec.paper.to_dict(self.gestures)}
        for name, r in self.results.items():
            out[name] = r.to_dict()
        out["description"] = self.spec.description
        out["n_lag"] = self.spec.n_lag
        return out


def _config_dict(cfg: object) -> dict:
    if hasattr(cfg, "to_dict"):
        return dict(cfg.to_dict())
    if dataclasses.is_dataclass(cfg):
        return {
            k: (v.name if hasattr(v, "name") and hasattr(v, "value") else v)
            for k, v in dataclasses.asdict(cfg).items()
        }
    return {"repr": repr(cfg)}


# ------------------------------------------------------------------------------------------------
def gestures_of(gesture_set: str) -> tuple[str, ...]:
    """The gesture names of ``"paper"`` (G1–G10) or ``"test4"`` (G1–G30)."""
    from glove.sim import handshapes

    if gesture_set == "paper":
        return tuple(handshapes.PAPER_GESTURES)
    if gesture_set == "test4":
        return tuple(handshapes.TEST4_GESTURES)
    raise SpottingError(f"unknown gesture set {gesture_set!r}; expected 'paper' or 'test4'")


def spotter_config(
    spec: TestSpec, name: str, *, seed: int = 0, overrides: Sequence[tuple[str, str, object]] = ()
):
    """The :class:`SpotterConfig` of configuration ``name`` (``"paper"``/``"ours"``) for a test,
    with the ``(config, field, value)`` overrides that name this configuration applied last."""
    from spotting.config import SpotterConfig

    mine = {f: v for c, f, v in overrides if c == name}
    if name == "paper":
        cfg = SpotterConfig.paper(n_lag=spec.n_lag)
        return dataclasses.replace(cfg, nongestures=spec.paper_nongestures, seed=seed, **mine)
    if name == "ours":
        return dataclasses.replace(
            SpotterConfig.ours(), n_lag=spec.n_lag, seed=seed, **{**OURS_OVERRIDES, **mine}
        )
    raise SpottingError(
        f"unknown configuration {name!r}; expected one of {', '.join(CONFIG_NAMES)}"
    )


def _test_script(gesture_set: str, reps: int):
    from glove.sim import scripts

    return (
        scripts.paper_test_sequence(reps)
        if gesture_set == "paper"
        else scripts.test4_sequence(reps)
    )


def make_user_data(
    gesture_set: str,
    settings: ExperimentSettings,
    *,
    progress: ProgressFn | None = None,
    only: int | None = None,
) -> list[UserData]:
    """Simulate every user's sessions for one gesture set (or only user index ``only``).

    Seeds: the users from ``(seed, 7)``; every session of user ``u`` from ``(seed, set, u, k)`` — so
    Tests 1–3 see exactly the same data, and a user's data does not depend on how many users there
    are.
    """
    from glove.sim import scripts, simulated

    sim = settings.sim if settings.sim is not None else calibrated_sim()
    gestures = gestures_of(gesture_set)
    set_id = 0 if gesture_set == "paper" else 1
    users = simulated.make_users(
        settings.users, np.random.default_rng([settings.seed, 7]), config=sim
    )
    out: list[UserData] = []
    for u, user in enumerate(users):
        if only is not None and u != only:
            continue
        rng = np.random.default_rng([settings.seed, set_id, u, 0])
        train_script = scripts.training_demonstrations(gestures, reps=settings.train_reps, rng=rng)
        train = simulated.simulate_session(
            train_script, user, seed=_seed(settings.seed, set_id, u, 1), config=sim
        )
        test = simulated.simulate_session(
            _test_script(gesture_set, settings.reps),
            user,
            seed=_seed(settings.seed, set_id, u, 2),
            config=sim,
        )
        transitions = None
        if gesture_set == "paper":
            steps = [
                (g, False, 1.0) for _ in range(MANUAL_TRANSITION_REPS) for g in ("G5", "G6", "G7")
            ]
            transitions = simulated.simulate_session(
                scripts.scripted(steps, name="manual-transitions"),
                user,
                seed=_seed(settings.seed, set_id, u, 3),
                config=sim,
            )
        out.append(UserData(user=user, train=train, test=test, transitions=transitions))
        if progress:
            progress(f"simulated user {u + 1}/{settings.users} ({gesture_set})")
    return out


def _seed(*parts: int) -> int:
    """A 32-bit seed derived from ``parts`` (stable across runs and platforms)."""
    return int(np.random.SeedSequence(list(parts)).generate_state(1)[0])


def training_recordings(ud: UserData, cfg) -> list[Recording]:
    """The sessions a spotter trains on: the demonstrations, plus the G5-G6-G7 transitions when
    ``cfg``
    asks for manual non-gestures."""
    out = [ud.train]
    if NonGestures.MANUAL in cfg.nongestures:
        if ud.transitions is None:
            raise SpottingError(
                "manual non-gestures need the G5-G6-G7 transitions session (10-gesture tests)"
            )
        out.append(ud.transitions)
    return out


def _demo_time(r: Recording) -> float:
    return float(r.meta.get("demonstration_time_s", r.duration_s))


@dataclass(frozen=True, eq=False)
class UserOutcome:
    """One user's spotter for one (test, configuration): what a job returns."""

    test: int
    config: str
    user_index: int
    user_id: int
    metrics: StreamMetrics
    spotter_config: object
    training_time_s: float
    computational_time_s: float
    spotting_s: float
    n_samples: int


def run_user(
    spec: TestSpec,
    name: str,
    ud: UserData,
    user_index: int,
    gestures: tuple[str, ...],
    *,
    seed: int = 0,
    overrides: Sequence[tuple[str, str, object]] = (),
) -> UserOutcome:
    """Train user ``ud``'s spotter with configuration ``name``; score it on the user's test."""
    from spotting.training.pipeline import train_spotter

    cfg = spotter_config(
        spec, name, seed=_seed(seed, spec.number, user_index, 3), overrides=overrides
    )
    recordings = training_recordings(ud, cfg)
    spotter, summary = train_spotter(recordings, cfg, gestures=gestures)
    t0 = time.perf_counter()
    spots = spotter.run(ud.test)
    spot_s = time.perf_counter() - t0
    return UserOutcome(
        test=spec.number,
        config=name,
        user_index=user_index,
        user_id=ud.user_id,
        metrics=stream_metrics(ud.test, spots, gestures=gestures),
        spotter_config=cfg,
        training_time_s=sum(_demo_time(r) for r in recordings),
        computational_time_s=float(summary.seconds),
        spotting_s=spot_s,
        n_samples=len(ud.test),
    )


_DATA_CACHE: dict[tuple, UserData] = {}


def _user_data(gesture_set: str, settings: ExperimentSettings, u: int) -> UserData:
    key = (
        gesture_set,
        settings.reps,
        settings.users,
        settings.train_reps,
        settings.seed,
        repr(settings.sim),
        u,
    )
    if key not in _DATA_CACHE:
        if (
            len(_DATA_CACHE) >= 2 * settings.users + 2
        ):  # a new reproduction: drop the previous one's data
            _DATA_CACHE.clear()
        _DATA_CACHE[key] = make_user_data(gesture_set, settings, only=u)[0]
    return _DATA_CACHE[key]


def _job(number: int, name: str, u: int, settings: ExperimentSettings) -> UserOutcome:
    """One unit of work (also the worker function of the process pool)."""
    with blas_threads(1):
        spec = TESTS[number]
        ud = _user_data(spec.gesture_set, settings, u)
        out = run_user(
            spec,
            name,
            ud,
            u,
            gestures_of(spec.gesture_set),
            seed=settings.seed,
            overrides=settings.spotter_overrides,
        )
        log.info(
            "test %d %s user %d: RR %.2f %%, %d insertions, training %.1f s",
            number,
            name,
            u,
            out.metrics.mean_rr_pct,
            out.metrics.n_insertions,
            out.computational_time_s,
        )
        return out


def _collect(spec: TestSpec, name: str, outs: list[UserOutcome]) -> ConfigResult:
    outs = sorted(outs, key=lambda o: o.user_index)
    return ConfigResult(
        name=name,
        spotter_config=outs[-1].spotter_config,
        metrics=StreamMetrics.combine([o.metrics for o in outs]),
        per_user={o.user_id: o.metrics for o in outs},
        training_time_s=float(np.mean([o.training_time_s for o in outs])),
        computational_time_s=float(np.mean([o.computational_time_s for o in outs])),
        spotting_us_per_sample=1e6
        * sum(o.spotting_s for o in outs)
        / max(1, sum(o.n_samples for o in outs)),
    )


def run_experiments(
    tests: Sequence[int] = (1, 2, 3, 4),
    settings: ExperimentSettings | None = None,
    *,
    configs: Sequence[str] = CONFIG_NAMES,
    progress: ProgressFn | None = None,
    jobs: int = 1,
) -> dict[int, TestResult]:
    """Run the given tests for the given configurations; returns test number → :class:`TestResult`.

    Every (test, configuration, user) is one job: simulate (or reuse) the user's sessions, train,
    spot, score. With ``jobs`` > 1 the jobs run in that many worker processes (spawned, each
    single-threaded BLAS), longest first; the results do not depend on ``jobs``.
    """
    settings = settings or ExperimentSettings()
    bad = [t for t in tests if t not in TESTS]
    if bad:
        raise SpottingError(f"unknown test(s) {bad}; the paper has tests {sorted(TESTS)}")
    badc = [c for c in configs if c not in CONFIG_NAMES]
    if badc:
        raise SpottingError(f"unknown configuration(s) {badc}; expected {', '.join(CONFIG_NAMES)}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise SpottingError(f"run_experiments: jobs must be a positive integer, got {jobs!r}")
    if settings.sim is None:
        settings = dataclasses.replace(settings, sim=calibrated_sim())
    numbers = sorted(dict.fromkeys(tests))
    work = [
        (n, c, u) for n in numbers for c in dict.fromkeys(configs) for u in range(settings.users)
    ]
    # Longest first: the 30-gesture test, then the paper's 10 000-iteration backprop.
    work.sort(key=lambda w: (TESTS[w[0]].gesture_set != "test4", w[1] != "paper", w[0], w[2]))
    outcomes: list[UserOutcome] = []

    def note(o: UserOutcome) -> None:
        outcomes.append(o)
        if progress:
            progress(
                f"test {o.test} {o.config} user {o.user_index + 1}/{settings.users}: "
                f"RR {o.metrics.mean_rr_pct:.1f}%"
            )

    if jobs == 1 or len(work) == 1:
        for n, c, u in work:
            note(_job(n, c, u, settings))
    else:
        import multiprocessing
        import os
        from concurrent.futures import ProcessPoolExecutor, as_completed

        # Spawned workers start single-threaded (OpenBLAS reads this at import) and inherit nothing
        # else.
        old = os.environ.get("OPENBLAS_NUM_THREADS")
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
        try:
            with ProcessPoolExecutor(
                max_workers=min(jobs, len(work)), mp_context=multiprocessing.get_context("spawn")
            ) as pool:
                futures = [pool.submit(_job, n, c, u, settings) for n, c, u in work]
                for f in as_completed(futures):
                    note(f.result())
        finally:
            if old is None:
                os.environ.pop("OPENBLAS_NUM_THREADS", None)
            else:
                os.environ["OPENBLAS_NUM_THREADS"] = old
    out: dict[int, TestResult] = {}
    for n in numbers:
        spec = TESTS[n]
        res = TestResult(spec=spec, gestures=gestures_of(spec.gesture_set))
        for c in dict.fromkeys(configs):
            res.results[c] = _collect(
                spec, c, [o for o in outcomes if o.test == n and o.config == c]
            )
        out[n] = res
    return out


def results_to_json(
    results: Mapping[int, TestResult],
    settings: ExperimentSettings | None = None,
    *,
    wall_time_s: float | None = None,
) -> dict:
    """The ``reproduce --json`` document: ``{"tests": {"1": {...}, ...}, "settings": {...}}``."""
    doc: dict = {"tests": {str(n): r.to_dict() for n, r in sorted(results.items())}}
    if settings is not None:
        sim = settings.sim if settings.sim is not None else None
        doc["settings"] = {
            "reps": settings.reps,
            "users": settings.users,
            "train_reps": settings.train_reps,
            "seed": settings.seed,
            "sim": _config_dict(sim)
            if sim is not None
            else {"calibrated_overrides": dict(CALIBRATED_SIM_OVERRIDES)},
            "spotter_overrides": [list(i) for i in settings.spotter_overrides],
        }
    if wall_time_s is not None:
        doc["wall_time_s"] = wall_time_s
    return doc


# ------------------------------------------------------------------------------------------------
# tables
def _fmt(v: float | None, digits: int = 1) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    return f"{v:.{digits}f}"


def format_table_ii(results: Mapping[int, TestResult]) -> str:
    """Table II: training time (simulated demonstration), computational time (measured training)."""
    names = [c for c in CONFIG_NAMES if any(c in r.results for r in results.values())]
    head = ["test", "setup"]
    head += ["reported train [s]", "reported comp [s]"]
    for c in names:
        head += [f"{c} train [s]", f"{c} comp [s]"]
    rows = []
    for n, r in sorted(results.items()):
        row = [
            str(n),
            r.spec.description,
            _fmt(r.spec.paper.training_time_s),
            _fmt(r.spec.paper.computational_time_s),
        ]
        for c in names:
            cr = r.results.get(c)
            row += [
                _fmt(cr.training_time_s) if cr else "",
                _fmt(cr.computational_time_s, 2) if cr else "",
            ]
        rows.append(row)
    return _grid(
        "Table II: training time (simulated demonstration) and computational time "
        "(training, measured)",
        head,
        rows,
    )


def format_table_iii(results: Mapping[int, TestResult]) -> str:
    """Table III: RR per gesture [%] and mean, reported | paper | ours for every test."""
    names = [c for c in CONFIG_NAMES if any(c in r.results for r in results.values())]
    gestures: list[str] = []
    for r in results.values():
        gestures += [g for g in r.gestures if g not in gestures]
    head = ["gesture"]
    for n in sorted(results):
        head += [f"T{n} rep."] + [f"T{n} {c}" for c in names]
    rows = []
    for g in gestures:
        row = [g]
        for _n, r in sorted(results.items()):
            if g not in r.gestures:
                row += [""] * (1 + len(names))
                continue
            row.append(_fmt(r.spec.paper.rr_of(g)))
            row += [
                _fmt(r.results[c].metrics.per_gesture[g].rr_pct) if c in r.results else ""
                for c in names
            ]
        rows.append(row)
    summary = [
        ("mean", lambda m: _fmt(m.mean_rr_pct, 2), lambda p: _fmt(p.mean_rr_pct)),
        ("trial", lambda m: _fmt(m.mean_trial_rr_pct, 2), lambda p: "–"),
        ("subst.", lambda m: str(m.substitutions), lambda p: "–"),
        ("insert.", lambda m: str(m.n_insertions), lambda p: "–"),
        ("delet.", lambda m: str(m.deletions), lambda p: "–"),
        ("ins/1000", lambda m: _fmt(m.insertions_per_1000, 2), lambda p: "–"),
        ("lat. ms", lambda m: _fmt(m.latency_summary_ms()["mean"], 0), lambda p: "–"),
    ]
    rows.append(None)
    for label, fm, fp in summary:
        row = [label]
        for _n, r in sorted(results.items()):
            row.append(fp(r.spec.paper))
            row += [fm(r.results[c].metrics) if c in r.results else "" for c in names]
        rows.append(row)
    return _grid(
        "Table III: recognition rate RR per gesture [%] (rep. = reported by the paper; "
        "trial = mean RR "
        "with insertions charged to the gesture approached)",
        head,
        rows,
    )


def _grid(title: str, head: list[str], rows: list[list[str] | None]) -> str:
    widths = [len(h) for h in head]
    for row in rows:
        if row is not None:
            widths = [max(w, len(c)) for w, c in zip(widths, row, strict=True)]

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        )

    rule = "-" * len(line(head))
    out = [title, line(head), rule]
    for row in rows:
        out.append(rule if row is None else line(row))
    return "\n".join(out)
