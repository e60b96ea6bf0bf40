"""The simulator calibration: the difficulty at which ``paper`` reproduces the paper's RR.

The simulator's difficulty (:data:`CALIBRATED_SIM_OVERRIDES`, applied by :func:`calibrated_sim`)
was calibrated once so that ``paper`` lands within ±1.5 points of the paper's mean RR in every
test; the calibration is documented beside the constant and in docs/spotting.md ("Reproducing the
paper").
"""

from __future__ import annotations

import dataclasses
from typing import Any

from glove.sim.config import SimConfig
from spotting.errors import SpottingError

CALIBRATED_SIM_OVERRIDES: dict[str, Any] = {
    "within_user_scale": 2.6,
    "finger_timing_spread": 0.15,
    "user_finger_lag_std": 0.05,
    "finger_lag_bias": (0.2, 0.2, 0.0, 0.0, 0.0, 0.0),
}
"""SimConfig fields that differ from the simulator's defaults, found by the calibration
(docs/spotting.md).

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


def calibrated_sim(**overrides: Any) -> SimConfig:
    """The calibrated :class:`glove.sim.config.SimConfig`, with optional further ``overrides``.

    Raises:
        SpottingError: an override names no ``SimConfig`` field.
    """
    fields = {f.name for f in dataclasses.fields(SimConfig)}
    values = {**CALIBRATED_SIM_OVERRIDES, **overrides}
    unknown = sorted(set(values) - fields)
    if unknown:
        raise SpottingError(
            f"unknown SimConfig field(s) {', '.join(unknown)}; "
            f"valid fields: {', '.join(sorted(fields))}"
        )
    return dataclasses.replace(SimConfig(), **values)
