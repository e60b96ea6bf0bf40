"""The demo: a user's spotter trained on their simulated demonstrations, then the simulated operator
performs a task through the whole pipeline (glove → spotter → Table I → jogging → cell → recorder).

Seeds: the synthetic users are the population of seed :data:`POPULATION_SEED` (user N is the same
person whatever ``seed``); ``seed`` draws the demonstrations, the spotter's training and the
session's glove. The spotter is the ``ours`` configuration (:meth:`SpotterConfig.ours`), trained on
20 demonstrations of each of the ten gestures of Table I; or, with :func:`enroll_demo_spotter`, the
population spotter (:mod:`spotting.training.population`) enrolled from ``k`` demonstrations of each.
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
from glove.sim.handshapes import PAPER_GESTURES
from glove.sim.scripts import training_demonstrations
from glove.sim.simulated import population, simulate_session
from glove.sim.synthetic_user import SyntheticUser
from spotting.config import SpotterConfig
from spotting.errors import SpottingError
from spotting.spotter import Spotter
from spotting.training.pipeline import train_spotter
from teleop.commands import CommandMap
from teleop.operator.operator import OperatorConfig, SimulatedOperator
from teleop.operator.tasks import Task
from teleop.operator.truth import SpottingScore, score_spotting

if TYPE_CHECKING:  # pragma: no cover
    from teleop.control.loop import TickState
    from teleop.recording.sinks import ViewerTarget

__all__ = [
    "JOG_SPEED_MPS",
    "LATCHED_JOG_SPEED_MPS",
    "PLACEMENT_TOLERANCE_M",
    "POPULATION_SEED",
    "TRAIN_REPS",
    "DemoResult",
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
JOG_SPEED_MPS = 0.05
"""The demo jogs at half the controller's default speed: a short tap (a command lasting ~0.3 s, the
least the spotter's filter and the hand's transitions allow) then moves ~2 cm instead of ~4 cm, fine
enough to place a box within 2 cm."""
LATCHED_JOG_SPEED_MPS = 0.025
"""Latched jogging goes on until STOP is spotted, ~0.7 s after the hand starts its move to G1 (its
transition and the filter): at 0.025 m/s the shortest step is ~2 cm, as in hold-to-jog."""
_REST_TOLERANCE_M = 0.005  # the box's bottom within this of the tray floor: it rests on it


def demo_user(user_id: int) -> SyntheticUser:
    """Synthetic user ``user_id`` (>= 1) of the demo's population."""
    return population([user_id], seed=POPULATION_SEED)[0]


def _key(seed: int, user: SyntheticUser, config: SpotterConfig) -> str:
    doc = {
        "seed": seed,
        "user": user.describe(),
        "config": config.to_dict(),
        "train_reps": TRAIN_REPS,
        "gestures": list(PAPER_GESTURES),
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def train_demo_spotter(
    user: SyntheticUser,
    seed: int,
    *,
    cache: Path | None = None,
    progress: Callable[[str, int, int, float], None] | None = None,
) -> tuple[Spotter, bool, float]:
    """The user's ``ours`` spotter, from ``cache`` when it holds the one for (seed, user, config).

    Returns:
        (spotter, whether it was trained now, training wall time [s]).
    """
    config = SpotterConfig.ours(seed=seed)
    key = _key(seed, user, config)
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
    script = training_demonstrations(PAPER_GESTURES, reps=TRAIN_REPS, rng=rng)
    demos = simulate_session(script, user, seed=int(rng.integers(2**31)))
    spotter, _summary = train_spotter([demos], config, progress=progress)
    spotter.meta["demo_key"] = key
    spotter.meta["demo"] = {"seed": seed, "user": user.user_id, "train_reps": TRAIN_REPS}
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
    """
    from spotting.experiments.enrollment_study import build_population_model
    from spotting.training.enrollment import enroll

    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise SpottingError(f"enroll_demo_spotter: k must be an integer >= 1, got {k!r}")
    t0 = time.perf_counter()
    model: Spotter | None = None
    if population_cache is not None and population_cache.is_file():
        try:
            model = Spotter.load(population_cache)
        except SpottingError as exc:
            log.warning("population model %s unreadable (%s): rebuilding", population_cache, exc)
    built = model is None
    if model is None:
        model = build_population_model(n_lag=SpotterConfig.ours().n_lag)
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

    def to_dict(self) -> dict:
        return {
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
            "corrections": self.corrections,
            "reaction_s": self.reaction_s,
            "sim_s": self.sim_s,
            "session_wall_s": self.session_wall_s,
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
) -> DemoResult:
    """Run the simulated operator through ``task`` on a fresh cell; write ``rrd`` if given.

    Args:
        progress: called with the session time [s] every simulated second.
        viewer: live Rerun viewers to stream to as well (``--spawn``, ``--connect``).
        extras_for: ``extras_for(cell)`` gives a context manager whose value has ``active`` and
            ``after_tick()`` (the CLI's video writer and MuJoCo window: ``teleop.cli.live.Extras``).
    """
    from teleop.control import JogConfig, JogController, JogMode
    from teleop.recording.recorder import Recorder
    from teleop.session import Session
    from teleop.sim.cell import Cell

    cmap = CommandMap.paper()
    cell = Cell()
    speed = JOG_SPEED_MPS if mode == "hold" else LATCHED_JOG_SPEED_MPS
    controller = JogController(cell, JogConfig(mode=JogMode(mode), linear_speed_mps=speed))
    if operator_config is None:
        operator_config = OperatorConfig(jog_speed_mps=speed)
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
        listeners: list[Callable[[TickState], None]] = [operator.listen]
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
        corrections=operator.corrections,
        reaction_s=operator.reaction_s,
        sim_s=result.sim_s,
        session_wall_s=result.wall_s,
        events=[{"t": e.t_s, "kind": e.kind, "text": e.text} for e in operator.events],
        final_box_m=box_m,
        tick_t_s=result.tick_t_s,
        tcp_pos_m=result.tcp_pos_m,
        truth=truth,
    )
