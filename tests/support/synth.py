"""Small synthetic labelled glove streams for the spotting tests: holds of fixed shapes with noise,
linear transitions between them, label and phase set (independent of the simulated glove)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from glove.io.recording import NO_LABEL, Phase, Recording
from glove.layout import N_SENSORS, RANGE_HI_DEG, RANGE_LO_DEG


def shapes(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """``n`` well-separated hand shapes named G1..Gn, plus a rest shape ``"rest"``."""
    rng = np.random.default_rng(seed)
    lo, hi = RANGE_LO_DEG, RANGE_HI_DEG
    out = {f"G{i + 1}": lo + (hi - lo) * rng.uniform(0.1, 0.9, N_SENSORS) for i in range(n)}
    out["rest"] = lo + 0.3 * (hi - lo)
    return out


def stream(
    sequence: Sequence[str],
    lib: dict[str, np.ndarray],
    *,
    hold: int = 40,
    transition: int = 20,
    noise_deg: float = 1.0,
    seed: int = 1,
    user: int = 0,
    rest_between: bool = False,
    meta: dict | None = None,
) -> Recording:
    """A recording that holds each class of ``sequence`` for ``hold`` samples with straight-line
    transitions of ``transition`` samples between consecutive shapes (starting and ending at
    rest)."""
    rng = np.random.default_rng(seed)
    names = sorted({s for s in sequence}, key=lambda s: (len(s), s))
    angles, labels, phases = [], [], []

    def add(a, lab, ph):
        angles.append(a)
        labels.append(lab)
        phases.append(ph)

    prev = lib["rest"]
    for _ in range(10):
        add(prev, NO_LABEL, Phase.REST)
    for g in sequence:
        target = lib[g]
        if rest_between and not np.array_equal(prev, lib["rest"]):
            for f in np.linspace(0, 1, transition, endpoint=False):
                add(prev + f * (lib["rest"] - prev), NO_LABEL, Phase.TRANSITION)
            prev = lib["rest"]
            for _ in range(5):
                add(prev, NO_LABEL, Phase.REST)
        for f in np.linspace(0, 1, transition, endpoint=False):
            add(prev + f * (target - prev), NO_LABEL, Phase.TRANSITION)
        for _ in range(hold):
            add(target, names.index(g), Phase.HOLD)
        prev = target
    for f in np.linspace(0, 1, transition, endpoint=False):
        add(prev + f * (lib["rest"] - prev), NO_LABEL, Phase.TRANSITION)
    a = np.array(angles) + rng.normal(0, noise_deg, (len(angles), N_SENSORS))
    n = a.shape[0]
    return Recording(
        t=np.arange(n) * 0.015,
        angles=a,
        button=np.zeros(n, bool),
        label=np.array(labels),
        phase=np.array(phases, np.uint8),
        user=np.full(n, user),
        class_names=tuple(names),
        source="synthetic",
        meta=meta or {},
    )


def demonstrations(gestures: Sequence[str], lib, reps: int = 5, seed: int = 1, **kw) -> Recording:
    """``reps`` demonstrations of each gesture, each from rest and back (the training protocol)."""
    seq = [g for _ in range(reps) for g in gestures]
    return stream(seq, lib, seed=seed, rest_between=True, **kw)
