"""The demo: a user's spotter trained on their simulated demonstrations, then the simulated operator
performs a task through the whole pipeline (glove → spotter → Table I → jogging → cell → recorder).

Seeds: the synthetic users are the population of seed :data:`POPULATION_SEED` (user N is the same
person whatever ``seed``); ``seed`` draws the demonstrations, the spotter's training and the
session's glove. The spotter is the configuration ``ours`` of the paper's Test 2 (ten gestures,
n = 3: :func:`spotting.experiments.paper_tests.spotter_config`, the same spotter ``reproduce``
measures offline) or, as the closed-loop baseline, the paper's own (``paper``), trained on 20
demonstrations of each of the ten gestures of Table I; or, with :func:`enroll_demo_spotter`, the
population spotter (:mod:`spotting.training.population`) enrolled from ``k`` demonstrations of each.

Any gesture set: the users may perform another hand-shape library (:func:`demo_user`), and the
operator any command map (:func:`run_demo`); the spotter is trained on the map's gestures
(:func:`demo_gestures`: Table I's ten for the paper's map), and cached under a key of those
gestures and the library's shapes too.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from glove.io.recording import Recording
from glove.layout import SAMPLE_PERIOD_S
from glove.sim.handshapes import HandShapeLibrary
from glove.sim.scripts import training_demonstrations
from glove.sim.simulated import population, simulate_session
from glove.sim.synthetic_user import SyntheticUser
from glove.validation import loads_json, read_regular_file
from spotting.config import SpotterConfig
from spotting.errors import SpottingError
from spotting.experiments.paper_tests import PAPER_GESTURES
from spotting.spotter import Spotter
from spotting.training.pipeline import train_spotter
from teleop.commands import Command, CommandMap
from teleop.operator.closed_loop import ClosedLoopFigures, closed_loop_figures
from teleop.operator.operator import OperatorConfig, SimulatedOperator
from teleop.operator.tasks import Task
from teleop.operator.truth import SpottingScore, score_spotting

if TYPE_CHECKING:  # pragma: no cover
    from teleop.control.loop import TickState
    from teleop.dataset.episode import Episode
    from teleop.recording.sinks import ViewerTarget
    from teleop.sim.robot import RobotSpec

__all__ = [
    "DEMO_CONFIGS",
    "JOG_SPEED_MPS",
    "LATCHED_JOG_SPEED_MPS",
    "PLACEMENT_TOLERANCE_M",
    "POPULATION_SEED",
    "TRAIN_REPS",
    "DemoResult",
    "demo_gestures",
    "demo_user",
    "enroll_demo_spotter",
    "run_demo",
    "train_demo_spotter",
]

log = logging.getLogger(__name__)

POPULATION_SEED = 0
TRAIN_REPS = 20
"""Demonstrations per gesture (the paper's)."""
PLACEMENT_TOLERANCE_M = 0.02
"""Success: the box's centre within this of the tray's centre, horizontally."""
JOG_SPEED_MPS = 0.10
"""The demo jogs at the controller's default speed (:class:`~teleop.control.JogConfig`)."""
LATCHED_JOG_SPEED_MPS = 0.05
"""Latched jogging goes on until STOP is spotted, ~0.7 s after the hand starts its move to G1 (its
transition and the filter): at 0.05 m/s the shortest step is ~3.5 cm."""
DEMO_CONFIGS = ("ours", "paper")
"""The named spotter configurations of the demo: ``ours`` and the paper's, as Test 2 trains them
(a path to a JSON file of :class:`SpotterConfig` fields is accepted too)."""
_REST_TOLERANCE_M = 0.005  # the box's bottom within this of the tray floor: it rests on it


def spotter_latency_s(spotter: Spotter) -> float:
    """How long after the hand arrives at a gesture ``spotter`` reports it at the earliest [s]:
    the stillness window and the minimum-active filter, one sample period each sample. The demo's
    operator knows it: the person made the demonstrations that trained the spotter."""
    c = spotter.config
    samples = c.stillness_window + c.min_active_k - 1
    return float(max(samples, 0) * SAMPLE_PERIOD_S)


def demo_user(user_id: int, library: HandShapeLibrary | None = None) -> SyntheticUser:
    """Synthetic user ``user_id`` (>= 1) of the demo's population, performing the shapes of
    ``library`` (the shipped one when ``None``; the same person whatever the library)."""
    return population([user_id], seed=POPULATION_SEED, library=library)[0]


def demo_gestures(command_map: CommandMap, library: HandShapeLibrary) -> tuple[str, ...]:
    """The gestures the demo's spotter learns: those of ``command_map``, in library order (the
    paper's map: G1-G10).

    Raises:
        SpottingError: a gesture of the map is not a shape of ``library``.
    """
    missing = [g for g in command_map.gestures if g not in library]
    if missing:
        raise SpottingError(
            f"command map {command_map.name!r}: gesture(s) {', '.join(missing)} are not in the "
            f"hand-shape library {library.name!r} ({library.describe_names()})"
        )
    return tuple(g for g in library.names if g in set(command_map.gestures))


def demo_spotter_config(name: str, seed: int) -> SpotterConfig:
    """The spotter configuration ``name`` of the demo, seeded.

    ``ours`` and ``paper`` (:data:`DEMO_CONFIGS`) are the configurations of the paper's Test 2
    (G1-G10, n = 3) that ``reproduce`` runs, so the demo's closed loop and the offline tables
    measure the same spotter. Anything else is read as a JSON file of :class:`SpotterConfig`
    fields (``SpotterConfig.to_dict()``; missing fields take the class defaults), its ``seed``
    replaced by ``seed``.

    Raises:
        SpottingError: an unknown name that is no readable file, or a file that is not a valid
            configuration (the message names the file).
    """
    from spotting.experiments.paper_tests import TESTS, spotter_config

    if name in DEMO_CONFIGS:
        return spotter_config(TESTS[2], name, seed=seed)
    path = Path(name)
    if not path.is_file():
        raise SpottingError(
            f"unknown demo spotter configuration {name!r}; expected one of "
            f"{', '.join(DEMO_CONFIGS)} or a JSON file of SpotterConfig fields"
        )
    raw = read_regular_file(path, str(path), SpottingError, max_bytes=2**20)
    doc = loads_json(raw, str(path), SpottingError, refusal="not a readable JSON file")
    try:
        return SpotterConfig.from_dict(doc, where=str(path)).replace(seed=seed)
    except (SpottingError, TypeError) as exc:
        raise SpottingError(f"{path}: {exc}") from None


def _key(seed: int, user: SyntheticUser, config: SpotterConfig, gestures: tuple[str, ...]) -> str:
    doc: dict[str, Any] = {
        "seed": seed,
        "user": user.describe(),  # with the library's digest when it is not the shipped one
        "config": config.to_dict(),
        "train_reps": TRAIN_REPS,
        "gestures": list(gestures),
    }
    if not user.library.is_shipped:
        doc["handshapes"] = user.library.digest
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def train_demo_spotter(
    user: SyntheticUser,
    seed: int,
    *,
    cache: Path | None = None,
    progress: Callable[[str, int, int, float], None] | None = None,
    config: str = "ours",
    gestures: tuple[str, ...] | None = None,
) -> tuple[Spotter, bool, float]:
    """The user's spotter of configuration ``config`` (:data:`DEMO_CONFIGS`) for ``gestures``
    (shapes of the user's library; default Table I's ten), from ``cache`` when it holds the one
    for (seed, user and library, configuration, gestures).

    Returns:
        (spotter, whether it was trained now, training wall time [s]).
    """
    name = config
    gestures = PAPER_GESTURES if gestures is None else tuple(gestures)
    user.library.check_names(gestures, "the demo's gestures")
    cfg = demo_spotter_config(name, seed)
    key = _key(seed, user, cfg, gestures)
    if cache is not None and cache.is_file():
        try:
            cached = Spotter.load(cache)
        except SpottingError as exc:
            log.warning("spotter cache %s unreadable (%s): retraining", cache, exc)
        else:
            if cached.meta.get("demo_key") == key:
                return cached, False, 0.0
            log.info("spotter cache %s is for other settings: retraining", cache)
    t0 = time.perf_counter()
    rng = np.random.default_rng([seed, user.user_id, 1])
    script = training_demonstrations(gestures, reps=TRAIN_REPS, rng=rng)
    demos = simulate_session(script, user, seed=int(rng.integers(2**31)))
    spotter, _summary = train_spotter([demos], cfg, progress=progress)
    spotter.meta["demo_key"] = key
    spotter.meta["demo"] = {
        "seed": seed,
        "user": user.user_id,
        "train_reps": TRAIN_REPS,
        "config": name,
        "gestures": list(gestures),
    }
    if not user.library.is_shipped:
        spotter.meta["demo"]["handshapes"] = user.library.describe()
    if cache is not None:
        spotter.save(cache)
    return spotter, True, time.perf_counter() - t0


def enroll_demo_spotter(
    user: SyntheticUser, seed: int, k: int, *, population_cache: Path | None = None
) -> tuple[Spotter, bool, float]:
    """The population spotter of the ten gestures (built once, kept in ``population_cache``),
    enrolled to ``user`` from ``k`` simulated demonstrations of every gesture.

    Returns:
        (enrolled spotter, whether the population model was built now, wall time [s] of building
        and enrolling).

    Raises:
        SpottingError: ``user`` performs another library than the shipped one (the population
            model is of Table I's gestures on the shipped shapes).
    """
    from spotting.experiments.enrollment_study import build_population_model
    from spotting.experiments.paper_tests import OURS_OVERRIDES
    from spotting.training.enrollment import enroll

    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise SpottingError(f"enroll_demo_spotter: k must be an integer >= 1, got {k!r}")
    if not user.library.is_shipped:
        raise SpottingError(
            "enrollment starts from the population spotter of the shipped library's ten gestures; "
            f"hand-shape library {user.library.name!r} has no population model"
        )
    t0 = time.perf_counter()
    model: Spotter | None = None
    if population_cache is not None and population_cache.is_file():
        try:
            model = Spotter.load(population_cache)
        except SpottingError as exc:
            log.warning("population model %s unreadable (%s): rebuilding", population_cache, exc)
    built = model is None
    if model is None:
        # the closed loop needs the demo's stillness gate and filter (docs/demo.md): without
        # them the population spotter reports the shapes the hand passes and pauses at
        model = build_population_model(
            n_lag=SpotterConfig.ours().n_lag,
            overrides={k: OURS_OVERRIDES[k] for k in ("stillness_window", "min_active_k")},
        )
        if population_cache is not None:
            model.save(population_cache)
    rng = np.random.default_rng([seed, user.user_id, 2])
    script = training_demonstrations(PAPER_GESTURES, reps=k, rng=rng)
    demos = simulate_session(script, user, seed=int(rng.integers(2**31)))
    spotter, _map = enroll(model, demos, k)
    spotter.meta["demo"] = {"seed": seed, "user": user.user_id, "enroll_k": k}
    return spotter, built, time.perf_counter() - t0


@dataclass
class DemoResult:
    """What one demo run did (see :meth:`to_dict` for the summary document)."""

    task: str
    seed: int
    user: int
    mode: str
    task_success: bool
    placement_error_m: float | None
    box_on_tray: bool | None
    goals_done: list[str]
    gave_up: str | None
    score: SpottingScore
    closed_loop: ClosedLoopFigures
    corrections: int
    reaction_s: float
    sim_s: float
    session_wall_s: float
    events: list[dict] = field(default_factory=list)
    final_box_m: list[float] | None = None
    tick_t_s: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    tcp_pos_m: np.ndarray = field(default_factory=lambda: np.empty((0, 3)), repr=False)
    truth: Recording | None = field(default=None, repr=False)
    """The operator's glove stream with its ground truth."""
    ended_by: str = "end"
    """How the session ended (:class:`teleop.session.EndReason`): ``end`` when the operator
    finished, ``interrupted`` on Ctrl-C (or SIGTERM / SIGHUP in the CLI)."""
    robot: str = "irb140"
    """The arm's name (:class:`~teleop.sim.robot.RobotSpec`)."""
    episode: Episode | None = field(default=None, repr=False)
    """The session tick by tick (:class:`~teleop.dataset.episode.Episode`), when asked for."""

    def to_dict(self) -> dict:
        return {
            "robot": self.robot,
            "task": self.task,
            "seed": self.seed,
            "user": self.user,
            "mode": self.mode,
            "task_success": self.task_success,
            "placement_error_m": self.placement_error_m,
            "box_on_tray": self.box_on_tray,
            "final_box_m": self.final_box_m,
            "goals_done": list(self.goals_done),
            "gave_up": self.gave_up,
            **self.score.to_dict(),
            **self.closed_loop.to_dict(),
            "corrections": self.corrections,
            "reaction_s": self.reaction_s,
            "sim_s": self.sim_s,
            "session_wall_s": self.session_wall_s,
            "ended_by": self.ended_by,
            "events": list(self.events),
        }


def run_demo(
    task: Task,
    user: SyntheticUser,
    spotter: Spotter,
    *,
    seed: int,
    mode: str = "hold",
    rrd: Path | None = None,
    operator_config: OperatorConfig | None = None,
    progress: Callable[[float], None] | None = None,
    viewer: ViewerTarget | None = None,
    extras_for: Callable[[Any], Any] | None = None,
    jog_speed_mps: float | None = None,
    oracle: bool = True,
    robot: RobotSpec | str | None = None,
    command_map: CommandMap | None = None,
    episode: bool = False,
) -> DemoResult:
    """Run the simulated operator through ``task`` on a fresh cell; write ``rrd`` if given.

    Args:
        command_map: the (gesture, button) → command table of the session and the operator
            (default Table I); it must cover the spotter's gestures and the task's commands.
        jog_speed_mps: the controller's jog speed (default :data:`JOG_SPEED_MPS` hold-to-jog,
            :data:`LATCHED_JOG_SPEED_MPS` latched).
        oracle: compute the task's oracle time (:mod:`teleop.operator.oracle`) for the efficiency.
        robot: the arm (a built-in name, a spec path or a spec; default the IRB 140-like arm).
        progress: called with the session time [s] every simulated second.
        viewer: live Rerun viewers to stream to as well (``--spawn``, ``--connect``).
        extras_for: ``extras_for(cell)`` gives a context manager whose value has ``active`` and
            ``after_tick()`` (the CLI's video writer and MuJoCo window: ``teleop.cli.live.Extras``).
        episode: keep the session tick by tick in :attr:`DemoResult.episode` (its task in words
            is :data:`~teleop.operator.task_names.TASK_TEXT`).
    """
    from teleop.build import build_cell
    from teleop.control import JogConfig, JogMode
    from teleop.recording.recorder import Recorder
    from teleop.session import Session

    cmap = CommandMap.paper() if command_map is None else command_map
    cmap.check_gestures(spotter.gesture_classes)
    speed = jog_speed_mps
    if speed is None:
        speed = JOG_SPEED_MPS if mode == "hold" else LATCHED_JOG_SPEED_MPS
    jog_config = JogConfig(mode=JogMode(mode), linear_speed_mps=speed)
    cell, controller = build_cell(robot, jog_config)
    if operator_config is None:
        operator_config = OperatorConfig(
            jog_speed_mps=speed, spotter_latency_s=spotter_latency_s(spotter)
        )
    glove_seed = int(np.random.SeedSequence([seed, user.user_id, 2]).generate_state(1)[0])
    operator = SimulatedOperator(
        task, user, cell, cmap, seed=glove_seed, mode=mode, config=operator_config
    )
    period = operator.period_s

    def tick(n: int, _total: int | None) -> None:
        if progress is not None and n % round(1.0 / period) == 0:
            progress(n * period)

    extras_cm = extras_for(cell) if extras_for is not None else contextlib.nullcontext()
    with Recorder(rrd, viewer=viewer) as rec, extras_cm as extras:
        commands: list[Command] = []
        listeners: list[Callable[[TickState], None]] = [
            operator.listen,
            lambda state: commands.append(state.command),
        ]
        if extras is not None and extras.active:
            listeners.append(lambda state: extras.after_tick())
        session = Session(
            operator,
            spotter,
            cmap,
            controller,
            cell,
            recorder=rec if rec.enabled else None,
            listeners=listeners,
        )
        result = session.run(progress=tick)
    truth = operator.truth()
    score = score_spotting(truth, result.spots, spotter.gesture_classes)
    err = on_tray = box_m = None
    success = operator.gave_up is None and operator.finished
    if task.place_box is not None:
        pos = np.array(result.boxes[task.place_box][0])
        half = float(cell.model.geom(f"{task.place_box}_geom").size[2])
        tray = cell.tray_position()
        err = float(np.linalg.norm(pos[:2] - tray[:2]))
        on_tray = bool(result.attached is None and abs(pos[2] - half - tray[2]) < _REST_TOLERANCE_M)
        box_m = pos.tolist()
        success = success and on_tray and err < PLACEMENT_TOLERANCE_M
    oracle_s = None
    if oracle:
        from teleop.operator.oracle import oracle_time

        # the same rest before the first gesture as the operator's: both start at the same time
        lead_in = operator_config.lead_in_s
        oracle_s = oracle_time(
            task, jog_config=jog_config, lead_in_s=lead_in, robot=cell.robot
        ).time_s
    figures = closed_loop_figures(
        truth,
        score,
        result.spots,
        cmap,
        intents=operator.intents,
        intent_kinds=operator.intent_kinds,
        tick_t_s=result.tick_t_s,
        tick_command=commands,
        tcp_pos_m=result.tcp_pos_m,
        session_s=result.sim_s,
        task_time_s=operator.task_end_s if success else None,
        oracle_time_s=oracle_s,
        jog_speed_mps=speed,
    )
    ep = None
    if episode:
        from teleop.dataset.episode import episode_from_trace
        from teleop.operator.task_names import TASK_TEXT

        ep = episode_from_trace(
            session.loop.trace(),
            robot=cell.robot.name,
            joint_names=cell.robot.joints,
            task=TASK_TEXT.get(task.name, task.name),
            period_s=session.loop.control_period_s,
            spots=result.spots,
            meta={
                "source": "demo",
                "task": task.name,
                "seed": seed,
                "user": user.user_id,
                "mode": mode,
                "task_success": bool(success),
                "ended_by": result.ended_by,
            },
        )
    return DemoResult(
        task=task.name,
        seed=seed,
        user=user.user_id,
        mode=mode,
        task_success=bool(success),
        placement_error_m=err,
        box_on_tray=on_tray,
        goals_done=list(operator.goals_done),
        gave_up=operator.gave_up,
        score=score,
        closed_loop=figures,
        corrections=operator.corrections,
        reaction_s=operator.reaction_s,
        sim_s=result.sim_s,
        session_wall_s=result.wall_s,
        events=[{"t": e.t_s, "kind": e.kind, "text": e.text} for e in operator.events],
        final_box_m=box_m,
        tick_t_s=result.tick_t_s,
        tcp_pos_m=result.tcp_pos_m,
        truth=truth,
        ended_by=result.ended_by,
        robot=cell.robot.name,
        episode=ep,
    )
