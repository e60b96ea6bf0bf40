"""One simulated user's sessions for a gesture set: training demonstrations, test, transitions.

Per user, :func:`make_user_data` simulates 20 demonstrations of every gesture of the test
(``glove.sim.scripts.training_demonstrations``), the test sequence (the paper's G8, G2, G3, G4, G5,
G6, G7, G1, G9, G10 repeated ``reps`` times; Test 4: the 30-gesture sequence) with a different
seed, and for the ten-gesture tests a short session of the G5→G6→G7 transitions that Test 3's
manual non-gestures are picked from.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from glove.io.recording import Recording
from glove.sim import scripts, simulated
from glove.sim.scripts import Script
from glove.sim.synthetic_user import SyntheticUser
from spotting.config import NonGestures, SpotterConfig
from spotting.errors import SpottingError
from spotting.experiments.calibration import calibrated_sim
from spotting.experiments.paper_tests import gestures_of
from spotting.experiments.settings import ExperimentSettings, derive_seed

MANUAL_TRANSITION_REPS = 5
"""Times the user performs G5, G6, G7 in a row, for Test 3's manual non-gesture picks."""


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

    user: SyntheticUser
    train: Recording
    test: Recording
    transitions: Recording | None = None

    @property
    def user_id(self) -> int:
        """The simulated user's id (0 for an empty test session)."""
        return int(np.asarray(self.test.user)[0]) if len(self.test) else 0


def _test_script(gesture_set: str, reps: int) -> Script:
    """The test sequence of a gesture set: the paper's ten gestures or Test 4's thirty."""
    return (
        scripts.paper_test_sequence(reps)
        if gesture_set == "paper"
        else scripts.test4_sequence(reps)
    )


def make_user_data(
    gesture_set: str,
    settings: ExperimentSettings,
    *,
    progress: Callable[[str], None] | None = None,
    only: int | None = None,
) -> list[UserData]:
    """Simulate every user's sessions for one gesture set (or only user index ``only``).

    Seeds: the users from ``(seed, 7)``; every session of user ``u`` from ``(seed, set, u, k)`` — so
    Tests 1–3 see exactly the same data, and a user's data does not depend on how many users there
    are. ``progress(note)`` is called after each user.
    """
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
            train_script, user, seed=derive_seed(settings.seed, set_id, u, 1), config=sim
        )
        test = simulated.simulate_session(
            _test_script(gesture_set, settings.reps),
            user,
            seed=derive_seed(settings.seed, set_id, u, 2),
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
                seed=derive_seed(settings.seed, set_id, u, 3),
                config=sim,
            )
        out.append(UserData(user=user, train=train, test=test, transitions=transitions))
        if progress:
            progress(f"simulated user {u + 1}/{settings.users} ({gesture_set})")
    return out


def training_recordings(ud: UserData, cfg: SpotterConfig) -> list[Recording]:
    """The sessions a spotter trains on: the demonstrations, plus the G5-G6-G7 transitions when
    ``cfg`` asks for manual non-gestures.

    Raises:
        SpottingError: manual non-gestures asked for, but ``ud`` has no transitions session.
    """
    out = [ud.train]
    if NonGestures.MANUAL in cfg.nongestures:
        if ud.transitions is None:
            raise SpottingError(
                "manual non-gestures need the G5-G6-G7 transitions session (10-gesture tests)"
            )
        out.append(ud.transitions)
    return out


def demonstration_time_s(r: Recording) -> float:
    """The time the operator spends demonstrating ``r`` [s] (Table II's *training time*): the
    simulator's ``meta["demonstration_time_s"]``, else the recording's duration."""
    return float(r.meta.get("demonstration_time_s", r.duration_s))
