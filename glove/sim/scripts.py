"""Session scripts: what the simulated operator does, as a sequence of :class:`Step` (gesture or
rest, button, hold time). The simulator adds the transitions between steps.

Scripts by name (``glove-teleop simulate --script NAME``): see :data:`SCRIPT_NAMES` and
:func:`script_by_name`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from glove.constants import SCRIPT_NAMES as SCRIPT_NAMES
from glove.errors import GloveValueError
from glove.sim.handshapes import PAPER_GESTURES, TEST4_GESTURES

PAPER_TEST_ORDER: tuple[str, ...] = ("G8", "G2", "G3", "G4", "G5", "G6", "G7", "G1", "G9", "G10")
"""The order of the paper's continuous test sequence (Tests 1–3)."""


@dataclass(frozen=True)
class Step:
    """One step of a script.

    Attributes:
        gesture: a library shape name (``"G1"``…``"G30"``), or ``None`` for the rest pose.
        button: the glove button during this step (from the transition into it to the end of its
            hold).
        hold_s: how long the shape is held [s] (before the simulator's hold-time spread).
    """

    gesture: str | None
    button: bool = False
    hold_s: float = 1.0

    def __post_init__(self) -> None:
        if self.gesture is not None and self.gesture not in TEST4_GESTURES:
            raise GloveValueError(
                f"script step: unknown gesture {self.gesture!r}; expected one of G1..G30 or None "
                "for rest"
            )
        hold = self.hold_s
        if (
            isinstance(hold, bool)
            or not isinstance(hold, (int, float))
            or not np.isfinite(hold)
            or hold <= 0
        ):
            raise GloveValueError(
                f"script step {self.gesture}: hold_s must be a positive number of seconds, got "
                f"{hold!r}"
            )
        object.__setattr__(self, "hold_s", float(hold))
        object.__setattr__(self, "button", bool(self.button))


@dataclass(frozen=True)
class Script:
    """A named sequence of steps."""

    name: str
    steps: tuple[Step, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", tuple(self.steps))
        if not self.steps:
            raise GloveValueError(f"script {self.name!r} has no steps")
        if not all(isinstance(s, Step) for s in self.steps):
            raise GloveValueError(f"script {self.name!r}: every step must be a Step")

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def gestures(self) -> tuple[str, ...]:
        """The distinct gestures the script shows, in order of first appearance."""
        return tuple(dict.fromkeys(s.gesture for s in self.steps if s.gesture is not None))

    @property
    def nominal_duration_s(self) -> float:
        """Sum of the hold times (transitions come on top)."""
        return float(sum(s.hold_s for s in self.steps))


def _check_gestures(gestures: Sequence[str], where: str) -> tuple[str, ...]:
    gestures = tuple(gestures)
    if not gestures:
        raise GloveValueError(f"{where}: expected at least one gesture")
    bad = [g for g in gestures if g not in TEST4_GESTURES]
    if bad:
        raise GloveValueError(f"{where}: unknown gesture(s) {bad}; expected names G1..G30")
    return gestures


def _check_count(n: int, what: str) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise GloveValueError(f"{what} must be a whole number >= 1, got {n!r}")
    return int(n)


def training_demonstrations(
    gestures: Sequence[str] = PAPER_GESTURES,
    reps: int = 20,
    rng: np.random.Generator | None = None,
    *,
    hold_s: tuple[float, float] = (1.0, 2.0),
    rest_s: tuple[float, float] = (0.8, 1.5),
) -> Script:
    """The paper's training demonstrations: each gesture shown ``reps`` times in a row, each
    demonstration a hold of U(``hold_s``) seconds followed by a rest of U(``rest_s``) seconds.

    The recording's duration is the demonstration ("training") time of Table II.
    """
    gestures = _check_gestures(gestures, "training_demonstrations")
    reps = _check_count(reps, "training_demonstrations: reps")
    rng = rng if rng is not None else np.random.default_rng(0)
    steps: list[Step] = []
    for g in gestures:
        for _ in range(reps):
            steps.append(Step(g, False, float(rng.uniform(*hold_s))))
            steps.append(Step(None, False, float(rng.uniform(*rest_s))))
    return Script("training", tuple(steps))


def paper_test_sequence(reps: int = 100, hold_s: float = 1.0) -> Script:
    """The paper's test sequence G8, G2, G3, G4, G5, G6, G7, G1, G9, G10, ``reps`` times over."""
    reps = _check_count(reps, "paper_test_sequence: reps")
    return Script(
        "paper-test", tuple(Step(g, False, hold_s) for _ in range(reps) for g in PAPER_TEST_ORDER)
    )


def test4_sequence(reps: int = 10, hold_s: float = 1.0) -> Script:
    """Test 4's sequence: the 30 gestures G1…G30 in order, repeated ``reps`` times."""
    reps = _check_count(reps, "test4_sequence: reps")
    return Script(
        "test4", tuple(Step(g, False, hold_s) for _ in range(reps) for g in TEST4_GESTURES)
    )


# its name starts with "test": stop pytest collecting it where imported
test4_sequence.__test__ = False  # type: ignore[attr-defined]


def random_sequence(
    gestures: Sequence[str],
    n: int,
    rng: np.random.Generator,
    *,
    hold_s: tuple[float, float] = (0.6, 2.0),
    rest_prob: float = 0.0,
    button_prob: float = 0.0,
) -> Script:
    """``n`` steps drawn at random from ``gestures`` (never the same twice in a row), holds of
    U(``hold_s``) seconds; each step is a rest with probability ``rest_prob`` and has the button
    pressed with probability ``button_prob``."""
    gestures = _check_gestures(gestures, "random_sequence")
    n = _check_count(n, "random_sequence: n")
    steps: list[Step] = []
    prev: str | None = None
    for _ in range(n):
        if rng.random() < rest_prob:
            g = None
        else:
            choices = [x for x in gestures if x != prev] or list(gestures)
            g = choices[int(rng.integers(len(choices)))]
        steps.append(
            Step(g, g is not None and bool(rng.random() < button_prob), float(rng.uniform(*hold_s)))
        )
        prev = g
    return Script("random", tuple(steps))


def scripted(steps: Iterable[tuple[str | None, bool, float]], name: str = "scripted") -> Script:
    """A script from ``(gesture or None, button, hold seconds)`` tuples, for other tools to use."""
    out = []
    for i, item in enumerate(steps):
        try:
            g, button, hold = item
        except (TypeError, ValueError):
            raise GloveValueError(
                f"scripted step {i}: expected (gesture or None, button, hold_s), got {item!r}"
            ) from None
        out.append(Step(g, button, hold))
    return Script(name, tuple(out))


def script_by_name(
    name: str, reps: int | None = None, rng: np.random.Generator | None = None
) -> Script:
    """A script from the registry.

    ``paper-test`` (``reps`` default 100), ``training`` (the ten paper gestures, ``reps`` default 20
    demonstrations each), ``training30`` (all thirty), ``test4`` (G1…G30 × ``reps``, default 10),
    ``random`` / ``random30`` (10 × ``reps`` random steps over the ten / thirty gestures, default
    10).

    Raises:
        GloveValueError: an unknown name (the valid names are listed).
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    if name == "paper-test":
        return paper_test_sequence(100 if reps is None else reps)
    if name == "training":
        return training_demonstrations(PAPER_GESTURES, 20 if reps is None else reps, rng)
    if name == "training30":
        s = training_demonstrations(TEST4_GESTURES, 20 if reps is None else reps, rng)
        return Script("training30", s.steps)
    if name == "test4":
        return test4_sequence(10 if reps is None else reps)
    if name in ("random", "random30"):
        gestures = PAPER_GESTURES if name == "random" else TEST4_GESTURES
        s = random_sequence(
            gestures, 10 * (10 if reps is None else _check_count(reps, "reps")), rng
        )
        return Script(name, s.steps)
    raise GloveValueError(f"unknown script {name!r}; valid names: {', '.join(SCRIPT_NAMES)}")
