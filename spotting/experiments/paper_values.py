"""The figures Neto et al. report for Tests 1–4 (Tables II and III), as data, with their source.

Source: Neto, Pereira, Pires & Moreira, *Real-Time and Continuous Hand Gesture Spotting: an Approach
Based on Artificial Neural Networks* (section III, Tables II–III). The mean recognition rates below
are the paper's (Tables II–III); the paper's public abstract agrees ("over 99 %" for ten gestures,
"over 96 %" for thirty, e.g. the abstract as indexed at
https://deepai.org/publication/real-time-and-continuous-hand-gesture-spotting-an-
approach-based-on-artificial-neural-networks).

Test 4's computational time, 140 min on a Core 2 Duo, is quoted from the paper by the project's
issue 12 ("Recognition beyond the paper").

Not known here: the per-gesture rows of Table III and the other times of Table II. The paper's full
text was not available to this project, and we do not invent numbers: those entries are ``None``
(JSON ``null``) and the tables print them as "–". Fill them in from the paper when it is at hand;
every consumer reads them from here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

PAPER_SOURCE = (
    "Neto, Pereira, Pires & Moreira, 'Real-Time and Continuous Hand Gesture Spotting: an Approach "
    "Based on Artificial Neural Networks', section III, Tables II-III "
    "(mean recognition rates)"
)


@dataclass(frozen=True)
class PaperTest:
    """What the paper reports for one test.

    Attributes:
        number: the test number (1–4). mean_rr_pct: mean recognition rate [%] (Table III, last row).
        per_gesture_rr_pct: gesture → RR [%] (Table III), ``None`` where unknown. training_time_s:
        time to demonstrate the training data [s] (Table II), ``None`` when unknown.
        computational_time_s: time to train the networks [s] (Table II), ``None`` when unknown.
        source: where the numbers come from.
    """

    number: int
    mean_rr_pct: float
    per_gesture_rr_pct: dict[str, float | None] = field(default_factory=dict)
    training_time_s: float | None = None
    computational_time_s: float | None = None
    source: str = PAPER_SOURCE

    def rr_of(self, gesture: str) -> float | None:
        """The paper's RR of ``gesture`` [%], or ``None`` when not known."""
        return self.per_gesture_rr_pct.get(gesture)

    def to_dict(self, gestures: tuple[str, ...]) -> dict:
        """The ``paper_reported`` JSON entry: mean RR and per-gesture RR (``None`` = not known)."""
        return {
            "mean_rr": self.mean_rr_pct,
            "per_gesture": {g: self.rr_of(g) for g in gestures},
            "training_time_s": self.training_time_s,
            "computational_time_s": self.computational_time_s,
            "source": self.source,
        }


PAPER_TESTS: dict[int, PaperTest] = {
    1: PaperTest(1, 98.4),
    2: PaperTest(2, 99.3),
    3: PaperTest(3, 99.8),
    4: PaperTest(4, 96.3, computational_time_s=140 * 60.0),
}
"""Test number → the paper's figures."""

PAPER_WEAKEST_TEST1 = "G6"
"""In Test 1, G6 is among the weakest: the G5→G6 transition passes near G7 (the paper's Fig. 2)."""
