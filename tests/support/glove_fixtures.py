"""Shared helpers for the glove tests: a hypothesis strategy for recordings and an exact comparison."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from glove.calibration import Calibration
from glove.io.recording import NO_LABEL, Phase, Recording
from glove.layout import N_SENSORS

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
class_name = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=8)


@st.composite
def recordings(draw, max_n: int = 25, with_raw: bool | None = None) -> Recording:
    n = draw(st.integers(0, max_n))
    dt = draw(hnp.arrays(np.float64, n, elements=st.floats(0, 1e3)))
    t = np.cumsum(dt) + draw(st.floats(-1e6, 1e6))
    t = np.maximum.accumulate(t)  # cumsum of non-negatives can still round down; keep it sorted
    angles = draw(hnp.arrays(np.float64, (n, N_SENSORS), elements=finite))
    names = draw(st.lists(class_name, max_size=4, unique=True))
    label = draw(hnp.arrays(np.int16, n, elements=st.integers(NO_LABEL, len(names) - 1)))
    phase = draw(hnp.arrays(np.uint8, n, elements=st.sampled_from([int(p) for p in Phase])))
    user = draw(hnp.arrays(np.int32, n, elements=st.integers(-5, 2**31 - 1)))
    raw_on = draw(st.booleans()) if with_raw is None else with_raw
    raw = draw(hnp.arrays(np.uint8, (n, N_SENSORS))) if raw_on else None
    gain = draw(hnp.arrays(np.float64, N_SENSORS, elements=st.floats(0.01, 10)))
    offset = draw(hnp.arrays(np.float64, N_SENSORS, elements=st.floats(-100, 100)))
    return Recording(
        t=t,
        angles=angles,
        button=draw(hnp.arrays(bool, n)),
        label=label,
        phase=phase,
        user=user,
        class_names=tuple(names),
        calibration=Calibration(gain, offset, draw(st.text(max_size=5))),
        source=draw(st.text(max_size=10)),
        period_s=draw(st.floats(1e-4, 1.0)),
        raw=raw,
        dropped_bytes=draw(st.integers(0, 10**9)),
        dropped_records=draw(st.integers(0, 10**6)),
        meta=draw(
            st.dictionaries(st.text(max_size=5), st.integers() | st.text(max_size=5), max_size=3)
        ),
    )


def assert_recordings_equal(a: Recording, b: Recording) -> None:
    """Every array bit for bit (dtype included) and every header field."""
    for k in ("t", "angles", "button", "label", "phase", "user"):
        x, y = getattr(a, k), getattr(b, k)
        assert x.dtype == y.dtype, k
        assert x.shape == y.shape, k
        assert x.tobytes() == y.tobytes(), k
    assert (a.raw is None) == (b.raw is None)
    if a.raw is not None:
        assert np.array_equal(a.raw, b.raw) and b.raw.dtype == np.uint8
    assert a.header() == b.header()


def simple_recording(
    n: int = 60, *, seed: int = 0, raw: bool = True, period_s: float = 0.015
) -> Recording:
    """A small labelled recording with a deterministic random walk of angles."""
    rng = np.random.default_rng(seed)
    cal = Calibration.default()
    raw_b = np.clip(128 + np.cumsum(rng.integers(-3, 4, (n, N_SENSORS)), axis=0), 1, 255).astype(
        np.uint8
    )
    labels = np.where(np.arange(n) % 20 < 10, 0, np.where(np.arange(n) % 20 < 15, 1, NO_LABEL))
    return Recording(
        t=np.arange(n) * period_s,
        angles=cal.to_degrees(raw_b),
        button=(np.arange(n) // 5) % 2 == 1,
        label=labels,
        phase=np.where(labels == NO_LABEL, Phase.TRANSITION, Phase.HOLD),
        user=np.full(n, 3),
        class_names=("fist", "open"),
        calibration=cal,
        source="test",
        period_s=period_s,
        raw=raw_b if raw else None,
        meta={"seed": seed},
    )
