"""``GloveSample``: one glove record in degrees, the contract between every source and spotter."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from glove.errors import GloveValueError
from glove.layout import N_SENSORS


@dataclass(frozen=True)
class GloveSample:
    """One glove record.

    Attributes:
        t: time since the stream began [s], from the sample clock (never the wall clock).
        angles: (22,) float64 joint angles [deg] in the order of :mod:`glove.layout`; read-only.
        button: the glove's two-state (wrist) button.
    """

    t: float
    angles: np.ndarray = field(repr=False)
    button: bool = False

    def __post_init__(self) -> None:
        angles = np.array(self.angles, dtype=np.float64)  # a private copy, so freezing is real
        if angles.shape != (N_SENSORS,):
            raise GloveValueError(f"expected {N_SENSORS} angles, got shape {angles.shape}")
        if not np.all(np.isfinite(angles)):
            bad = int(np.flatnonzero(~np.isfinite(angles))[0])
            raise GloveValueError(
                f"angle {bad} is not finite ({float(angles[bad])!r}); expected degrees"
            )
        t = float(self.t)
        if not np.isfinite(t):
            raise GloveValueError(f"sample time must be finite, got {self.t!r}")
        angles.setflags(write=False)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "button", bool(self.button))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GloveSample):
            return NotImplemented
        return (
            self.t == other.t
            and self.button == other.button
            and bool(np.array_equal(self.angles, other.angles))
        )

    __hash__ = None  # type: ignore[assignment]  # arrays are not hashable
