"""``SpotterConfig``: every setting of a spotter and its training, with the ``paper`` and ``ours`` presets."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from spotting.errors import SpottingError

TRAINERS = ("backprop", "fast")
NONGESTURE_MODES = ("none", "manual", "mined", "random", "mined+random")


@dataclass(frozen=True)
class SpotterConfig:
    """Settings of the two-network spotter and of :func:`spotting.training.pipeline.train_spotter`.

    Attributes:
        n_lag: n in the feature vector [x(t), x(t−n)] (samples; 1 in Test 1, 3 in Tests 2–4).
        hidden: hidden units of both nets (44 in the paper).
        trainer: ``"backprop"`` (the paper's, eqs. 2–9) or ``"fast"`` (full-batch iRprop+).
        epochs: training epochs (10 000 for backprop in the paper).
        alpha: backprop learning rate α.
        beta: backprop momentum β.
        accept_threshold: net 1 accepts a pattern when its highest output is at least this.
        reject_threshold: net 2 vetoes an accepted pattern when its highest output is at least this.
        nongestures: how net 2's classes are obtained: ``"none"`` (no net 2), ``"manual"`` (picked
            transition samples, the paper's Test 3), ``"mined"`` (net 1's false accepts on training
            transitions, clustered), ``"random"`` (random hand shapes away from every gesture), or
            ``"mined+random"``.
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
    """

    n_lag: int = 3
    hidden: int = 44
    trainer: str = "backprop"
    epochs: int = 10_000
    alpha: float = 0.1
    beta: float = 0.1
    accept_threshold: float = 0.5
    reject_threshold: float = 0.5
    nongestures: str = "none"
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
        number("alpha", 1e-12, 1e6)
        number("beta", 0.0, 0.999999)
        number("accept_threshold", 0.0, 1.0)
        number("reject_threshold", 0.0, 1.0)
        number("weight_decay", 0.0, 1e6)
        number("negative_edge", 0.0, 0.5)
        if self.trainer not in TRAINERS:
            raise SpottingError(
                f"SpotterConfig.trainer must be one of {', '.join(TRAINERS)}, got {self.trainer!r}"
            )
        if self.nongestures not in NONGESTURE_MODES:
            raise SpottingError(
                f"SpotterConfig.nongestures must be one of {', '.join(NONGESTURE_MODES)}, got {self.nongestures!r}"
            )

    @classmethod
    def paper(cls, n_lag: int = 3, **overrides) -> SpotterConfig:
        """The paper's spotter: backprop α = β = 0.1 for 10 000 epochs, no filter, no net 2.

        Test 3 adds the manual non-gestures: ``SpotterConfig.paper(nongestures="manual")``.
        One pattern per demonstration (the middle of each hold) and one all-zero negative per
        transition.
        """
        return cls(n_lag=n_lag, **overrides)

    @classmethod
    def ours(cls, n_lag: int = 3, **overrides) -> SpotterConfig:
        """Our spotter: iRprop+ (fast), mined + random non-gestures, the minimum-active filter.

        k = 8 samples (at most 105 ms added latency), m = 3: measured on the simulated glove (user
        1, training demonstrations + a free session, the paper's sequence × 50), k = 1/4/8/12 gave
        100/86/42/16 insertions per 1000 gestures at mean RR 93.4/92.0/91.2/91.0 % and latency p95
        0/15/64/125 ms; m = 3 instead of 1 cut spurious switches from 33 to 5 at k = 4 (README,
        "Training and evaluating").
        """
        base = dict(
            n_lag=n_lag,
            trainer="fast",
            epochs=400,
            nongestures="mined+random",
            min_active_k=8,
            release_m=3,
            patterns_per_hold=10,
            negatives_per_transition=8,
            weight_decay=1e-4,
        )
        base.update(overrides)
        return cls(**base)

    def replace(self, **changes) -> SpotterConfig:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict, *, where: str = "config") -> SpotterConfig:
        if not isinstance(d, dict):
            raise SpottingError(f"{where}: expected a JSON object, got {type(d).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise SpottingError(f"{where}: unknown SpotterConfig field(s) {', '.join(unknown)}")
        return cls(**d)
