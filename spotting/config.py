"""``SpotterConfig``: every setting of a spotter and its training, with the ``paper`` and ``ours``
presets, and the vocabulary of its settings (:class:`Trainer`, :class:`BackpropMode`,
:class:`NonGestures`)."""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any

from spotting.errors import SpottingError


class Trainer(enum.StrEnum):
    """Which trainer fits both nets; the value is the word in configs, model files and the CLI."""

    BACKPROP = "backprop"
    """The paper's backpropagation with momentum (eqs. 2-9)."""
    FAST = "fast"
    """Full-batch iRprop+."""


class BackpropMode(enum.StrEnum):
    """How the paper's backprop presents the patterns (``spotting.training.trainers`` says why)."""

    BATCH = "batch"
    """One update per epoch with the mean gradient over all patterns."""
    ONLINE = "online"
    """One update per pattern (eqs. 7-9 as written), in a shuffled order every epoch."""


class NonGestures(enum.Flag):
    """Where net 2's non-gesture classes come from; sources combine (``MINED | RANDOM``).

    Written as the source words joined by ``+`` in definition order (``"none"``, ``"manual"``,
    ``"mined"``, ``"random"``, ``"mined+random"``), see :meth:`parse` and :attr:`word`.
    """

    NONE = 0
    """No net 2 (classes named non-gestures in the data are then net 1's negatives)."""
    MANUAL = enum.auto()
    """Picked transition samples, the paper's Test 3."""
    MINED = enum.auto()
    """Net 1's false accepts on the training movements, clustered."""
    RANDOM = enum.auto()
    """Random hand shapes away from every gesture, clustered."""

    @classmethod
    def parse(cls, value: NonGestures | str) -> NonGestures:
        """The flag of ``value``: a :class:`NonGestures` or its word (``"mined+random"``).

        Raises:
            SpottingError: an unknown word.
        """
        if isinstance(value, cls):
            return value
        if not isinstance(value, str):
            raise SpottingError(f"non-gesture mode must be a string, got {value!r}")
        if value == "none":
            return cls.NONE
        out = cls.NONE
        for part in value.split("+"):
            member = cls.__members__.get(part.upper())
            if member is None or member is cls.NONE or part != part.lower():
                raise SpottingError(
                    f"unknown non-gesture mode {value!r}; expected one of "
                    f"{', '.join(NONGESTURE_MODES)} (sources joined by '+')"
                )
            out |= member
        return out

    @property
    def word(self) -> str:
        """The mode as it is written in configs and model files (``"mined+random"``)."""
        parts = [str(m.name).lower() for m in type(self) if m and m in self]
        return "+".join(parts) or "none"

    def __str__(self) -> str:
        return self.word


TRAINERS = tuple(t.value for t in Trainer)
"""The trainer words."""
BACKPROP_MODES = tuple(m.value for m in BackpropMode)
"""The backprop mode words."""
NONGESTURE_MODES = ("none", "manual", "mined", "random", "mined+random")
"""The non-gesture modes the presets and the CLI use (any ``+`` combination of sources parses)."""


ADDED_FIELDS: dict[str, Any] = {
    "backprop_mode": "batch",
    "stillness_window": 0,
    "stillness_deg_s": 0.0,
    "stillness_scale": 1.5,
}
"""Fields added after the first model files, with the defaults those files mean."""


@dataclass(frozen=True)
class SpotterConfig:
    """Settings of the two-network spotter and of :func:`spotting.training.pipeline.train_spotter`.

    Attributes:
        n_lag: n in the feature vector [x(t), x(t−n)] (samples; 1 in Test 1, 3 in Tests 2–4).
        hidden: hidden units of both nets (44 in the paper).
        trainer: :attr:`Trainer.BACKPROP` (the paper's, eqs. 2–9) or :attr:`Trainer.FAST`
            (full-batch iRprop+); its word is accepted too.
        epochs: training epochs (10 000 for backprop in the paper).
        backprop_mode: for :attr:`Trainer.BACKPROP`: :attr:`BackpropMode.BATCH` (one update per
            epoch with the mean gradient) or :attr:`BackpropMode.ONLINE` (one update per pattern,
            eqs. 7–9 as written); its word is accepted too. Model files written before this
            field existed load as ``BATCH``, the only reading they could have been trained with.
        alpha: backprop learning rate α.
        beta: backprop momentum β.
        accept_threshold: net 1 accepts a pattern when its highest output is at least this.
        reject_threshold: net 2 vetoes an accepted pattern when its highest output is at least this.
        nongestures: how net 2's classes are obtained, a :class:`NonGestures` (or its word):
            ``NONE`` (no net 2), ``MANUAL`` (picked transition samples, the paper's Test 3),
            ``MINED`` (net 1's false accepts on training transitions, clustered), ``RANDOM``
            (random hand shapes away from every gesture), or a combination (``MINED | RANDOM``).
        max_nongesture_classes: at most this many automatic non-gesture classes (k-means clusters).
        min_active_k: the minimum-active filter's k (samples a gesture must be decided before it is
            reported); 1 disables it.
        release_m: the filter's m (samples without the gesture before it is released).
        seed: seed of every random choice in training (initial weights, sampling, k-means).
        patterns_per_hold: training patterns taken from each labelled hold (evenly spaced; 0 = all).
        negatives_per_transition: all-zero-target patterns taken from each transition/rest segment
            for net 1 (evenly spaced; 0 = none, -1 = all).
        negative_edge: fraction of each movement between two holds, at either end, from which no
            negatives are taken (the hand is still at the gesture there).
        mining_folds: for ``"mined"``: 1 = score the training movements with the final net 1;
            F > 1 = cross-fitted, each of F folds of movements scored by a net 1 trained without it.
        random_shapes: number of random hand shapes drawn for ``"random"`` non-gestures (at most
            twice the number of gesture patterns).
        weight_decay: L2 penalty added to the loss of the fast trainer (0 = none, the paper's loss).
        stillness_window: w of the stillness gate (:mod:`spotting.stillness`): no gesture is
            accepted while the hand speed over the last w samples exceeds ``stillness_deg_s``;
            0 = no gate (the paper).
        stillness_deg_s: the gate's speed threshold [deg/s]; 0 = fitted by training as
            ``stillness_scale`` × the 95th percentile of the speed on the training holds.
        stillness_scale: the margin of that fit.
    """

    n_lag: int = 3
    hidden: int = 44
    trainer: Trainer = Trainer.BACKPROP
    epochs: int = 10_000
    backprop_mode: BackpropMode = BackpropMode.BATCH
    alpha: float = 0.1
    beta: float = 0.1
    accept_threshold: float = 0.5
    reject_threshold: float = 0.5
    nongestures: NonGestures = NonGestures.NONE
    max_nongesture_classes: int = 8
    min_active_k: int = 1
    release_m: int = 1
    seed: int = 0
    patterns_per_hold: int = 1
    negatives_per_transition: int = 1
    negative_edge: float = 0.25
    mining_folds: int = 1
    random_shapes: int = 2000
    weight_decay: float = 0.0
    stillness_window: int = 0
    stillness_deg_s: float = 0.0
    stillness_scale: float = 1.5

    def __post_init__(self) -> None:
        def integer(name: str, lo: int) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise SpottingError(f"SpotterConfig.{name} must be an integer >= {lo}, got {v!r}")

        def number(name: str, lo: float, hi: float) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo <= v <= hi):
                raise SpottingError(
                    f"SpotterConfig.{name} must be a number in [{lo}, {hi}], got {v!r}"
                )

        integer("n_lag", 0)
        integer("hidden", 1)
        integer("epochs", 1)
        integer("max_nongesture_classes", 1)
        integer("min_active_k", 1)
        integer("release_m", 1)
        integer("seed", 0)
        integer("patterns_per_hold", 0)
        integer("negatives_per_transition", -1)
        integer("random_shapes", 1)
        integer("mining_folds", 1)
        integer("stillness_window", 0)
        number("stillness_deg_s", 0.0, 1e6)
        number("stillness_scale", 1e-3, 1e3)
        number("alpha", 1e-12, 1e6)
        number("beta", 0.0, 0.999999)
        number("accept_threshold", 0.0, 1.0)
        number("reject_threshold", 0.0, 1.0)
        number("weight_decay", 0.0, 1e6)
        number("negative_edge", 0.0, 0.5)
        # Words (from JSON, the CLI, overrides) become the enums; frozen, hence object.__setattr__.
        try:
            trainer = Trainer(self.trainer)
        except ValueError:
            raise SpottingError(
                f"SpotterConfig.trainer must be one of {', '.join(TRAINERS)}, got {self.trainer!r}"
            ) from None
        object.__setattr__(self, "trainer", trainer)
        try:
            backprop_mode = BackpropMode(self.backprop_mode)
        except ValueError:
            raise SpottingError(
                f"SpotterConfig.backprop_mode must be one of {', '.join(BACKPROP_MODES)}, "
                f"got {self.backprop_mode!r}"
            ) from None
        object.__setattr__(self, "backprop_mode", backprop_mode)
        try:
            nongestures = NonGestures.parse(self.nongestures)
        except SpottingError as exc:
            raise SpottingError(f"SpotterConfig.nongestures: {exc}") from None
        object.__setattr__(self, "nongestures", nongestures)

    @classmethod
    def paper(cls, n_lag: int = 3, **overrides: Any) -> SpotterConfig:
        """The paper's spotter: backprop α = β = 0.1 for 10 000 epochs, no filter, no net 2.

        The updates are per pattern (eqs. 7–9 as written, ``backprop_mode=ONLINE``): measured on
        the calibrated simulator (seed 0, 1 user) this reading lands all four tests within 1.5
        points of the paper (mean RR 99.7 / 99.7 / 99.0 / 97.4 % against 98.4 / 99.3 / 99.8 /
        96.3), where one mean-gradient update per epoch (``backprop_mode="batch"``) underfits
        Test 4's 30 classes (55.5 %); docs/spotting.md has both tables.
        Test 3 adds the manual non-gestures: ``SpotterConfig.paper(nongestures="manual")``.
        One pattern per demonstration (the middle of each hold) and one all-zero negative per
        transition.
        """
        base: dict[str, Any] = dict(n_lag=n_lag, backprop_mode=BackpropMode.ONLINE)
        base.update(overrides)
        return cls(**base)

    @classmethod
    def ours(cls, n_lag: int = 3, **overrides: Any) -> SpotterConfig:
        """Our spotter: iRprop+ (fast), mined + random non-gestures, the minimum-active filter.

        k = 8 samples (at most 105 ms added latency), m = 3: measured on the simulated glove (user
        1, training demonstrations + a free session, the paper's sequence × 50), k = 1/4/8/12 gave
        100/86/42/16 insertions per 1000 gestures at mean RR 93.4/92.0/91.2/91.0 % and latency p95
        0/15/64/125 ms; m = 3 instead of 1 cut spurious switches from 33 to 5 at k = 4
        (docs/spotting.md, "Training and evaluating").
        """
        base: dict[str, Any] = dict(
            n_lag=n_lag,
            trainer=Trainer.FAST,
            epochs=400,
            nongestures=NonGestures.MINED | NonGestures.RANDOM,
            min_active_k=8,
            release_m=3,
            patterns_per_hold=10,
            negatives_per_transition=8,
            weight_decay=1e-4,
        )
        base.update(overrides)
        return cls(**base)

    def replace(self, **changes: Any) -> SpotterConfig:
        """A copy with ``changes`` applied (enum fields accept their words)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields; the enums as their words (``"fast"``, ``"mined+random"``).

        The fields of :data:`ADDED_FIELDS` are left out while they hold their defaults, so a model
        that does not use them is written byte for byte as before they existed (and older readers
        still load it).
        """
        d = dataclasses.asdict(self)
        d["trainer"] = self.trainer.value
        d["backprop_mode"] = self.backprop_mode.value
        d["nongestures"] = self.nongestures.word
        for name, default in ADDED_FIELDS.items():
            if d[name] == default:
                del d[name]
        return d

    @classmethod
    def from_dict(
        cls, d: object, *, where: str = "config", complete: bool = False
    ) -> SpotterConfig:
        """The config of a :meth:`to_dict` object (e.g. a model file header).

        Args:
            complete: require every field but those of :data:`ADDED_FIELDS` (a model file's
                header: a field lost to damage must not fall back to its default, ``min_active_k``
                8 silently becoming 1).

        Raises:
            SpottingError: not an object, an unknown or (``complete``) missing field, or an
                invalid value.
        """
        if not isinstance(d, dict):
            raise SpottingError(f"{where}: expected a JSON object, got {type(d).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise SpottingError(f"{where}: unknown SpotterConfig field(s) {', '.join(unknown)}")
        if complete:
            missing = [k for k in sorted(known - set(d)) if k not in ADDED_FIELDS]
            if missing:
                raise SpottingError(
                    f"{where}: missing SpotterConfig field(s) {', '.join(missing)}; a model file "
                    f"names every field (a damaged header?)"
                )
        return cls(**d)
