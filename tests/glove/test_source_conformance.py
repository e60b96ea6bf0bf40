"""The one conformance test every ``GloveSource`` passes (docs/architecture.md, "How to add …";
GRT runs one template per classifier).

To add a source, append a ``pytest.param(factory, id="name")`` to ``SOURCE_FACTORIES``:
``factory(tmp_path)`` returns a fresh, open source that yields a finite stream of at least 50
samples and then stops (``StopIteration``); calling it twice must give two identical streams
(determinism). A factory that needs a helper running beside the source (e.g. the serial emulator)
registers its cleanup with ``_CLEANUPS``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from glove.cyberglove.driver import CyberGloveII
from glove.cyberglove.emulator import CyberGloveEmulator, default_raw
from glove.io.replay import ReplaySource
from glove.layout import N_SENSORS
from glove.sample import GloveSample
from glove.sim.simulated import SimulatedGlove
from glove.source import GloveSource, GloveStream, SourceClosedError

MIN_SAMPLES = 50
_CLEANUPS: list = []


def _replay(tmp_path) -> GloveSource:
    from tests.support.glove_fixtures import simple_recording

    path = tmp_path / "conformance.npz"
    if not path.exists():
        simple_recording(80, seed=5).save(path)
    return ReplaySource(path)


def _simulated(tmp_path) -> GloveSource:
    from glove.sim.scripts import scripted
    from glove.sim.simulated import SimulatedGlove, make_users

    user = make_users(1, np.random.default_rng(2))[0]
    script = scripted(
        [("G1", False, 0.5), (None, True, 0.4), ("G7", False, 0.5)], name="conformance"
    )
    return SimulatedGlove(script, user, seed=11)


def _serial(tmp_path) -> GloveSource:
    n = 70
    emu = CyberGloveEmulator(default_raw(n), (np.arange(n) // 9) % 2 == 1).start()
    _CLEANUPS.append(emu.stop)
    return CyberGloveII(emu.port, n_samples=n, timeout_s=1.0)


def _registry(kind: str, tmp_path) -> GloveSource:
    from glove.registry import SourceOptions, open_source

    if kind == "replay":
        _replay(tmp_path)
        src = open_source(f"replay:{tmp_path / 'conformance.npz'}")
    else:
        src = open_source("sim", SourceOptions(user=2, seed=3))
    assert isinstance(src, GloveSource)
    return src


SOURCE_FACTORIES = [
    pytest.param(_replay, id="replay"),
    pytest.param(_serial, id="serial-emulator"),
    pytest.param(_simulated, id="simulated"),
    # the registry's kinds, opened by name as `run --glove` and `record --glove` open them
    pytest.param(lambda tmp_path: _registry("sim", tmp_path), id="registry-sim"),
    pytest.param(lambda tmp_path: _registry("replay", tmp_path), id="registry-replay"),
    # --- more sources go here ---
]


@pytest.fixture(autouse=True)
def _cleanup():
    yield
    while _CLEANUPS:
        _CLEANUPS.pop()()


def _drain(src: GloveSource, limit: int = 100_000) -> list[GloveSample]:
    out = []
    for s in src:
        out.append(s)
        assert len(out) <= limit, "stream did not end"
    return out


@pytest.fixture(params=SOURCE_FACTORIES)
def factory(request):
    return request.param


def test_is_a_glove_source_with_a_positive_period(factory, tmp_path):
    with factory(tmp_path) as src:
        assert isinstance(src, GloveSource)
        assert isinstance(src, GloveStream)  # the consumer's contract (typing.Protocol)
        assert math.isfinite(src.period_s) and src.period_s > 0
        assert not src.closed


def test_yields_valid_samples(factory, tmp_path):
    with factory(tmp_path) as src:
        samples = _drain(src)
    assert len(samples) >= MIN_SAMPLES
    for s in samples:
        assert isinstance(s, GloveSample)
        assert isinstance(s.angles, np.ndarray) and s.angles.shape == (N_SENSORS,)
        assert s.angles.dtype == np.float64 and np.all(np.isfinite(s.angles))
        assert isinstance(s.button, bool) and isinstance(s.t, float)


def test_time_is_non_decreasing_and_spaced_about_one_period(factory, tmp_path):
    with factory(tmp_path) as src:
        period = src.period_s
        t = np.array([s.t for s in _drain(src)])
    dt = np.diff(t)
    assert np.all(dt >= 0)
    assert np.median(dt) == pytest.approx(period, rel=0.05)


def test_ground_truth_is_named_the_same_way_by_every_source(factory, tmp_path):
    from glove.io.recording import Phase

    with factory(tmp_path) as src:
        assert src.label is None and src.phase is Phase.UNKNOWN  # nothing returned yet
        labels = set()
        for _ in src:
            assert src.label is None or isinstance(src.label, str)
            assert isinstance(src.phase, Phase)
            labels.add(src.label)
    # a source that knows its ground truth says so (a real glove does not)
    if not isinstance(src, CyberGloveII):
        assert labels - {None}, "the replay and simulated streams carry labels"


def test_close_is_idempotent_and_iteration_after_close_raises(factory, tmp_path):
    src = factory(tmp_path)
    next(src)
    src.close()
    src.close()
    assert src.closed
    with pytest.raises(SourceClosedError):
        next(src)


def test_context_manager_closes(factory, tmp_path):
    with factory(tmp_path) as src:
        next(src)
    assert src.closed
    with pytest.raises(SourceClosedError):
        next(src)


def test_two_sources_from_one_factory_give_identical_streams(factory, tmp_path):
    with factory(tmp_path) as a:
        first = _drain(a)
    with factory(tmp_path) as b:
        second = _drain(b)
    assert first == second


def _first_sample(stream: GloveStream) -> GloveSample:
    """A consumer typed against the protocol only (mypy checks the sources below against it)."""
    with stream:
        return next(iter(stream))


def test_the_protocol_is_what_a_consumer_relies_on(tmp_path):
    for param in SOURCE_FACTORIES:
        (make,) = param.values
        assert isinstance(_first_sample(make(tmp_path)), GloveSample)


def _sources_are_streams(
    a: ReplaySource, b: CyberGloveII, c: SimulatedGlove
) -> tuple[GloveStream, GloveStream, GloveStream]:
    """Never called: mypy checks here that every source class satisfies the protocol."""
    return a, b, c


class _DuckSource:
    """A source that is not a GloveSource but has every member the protocol names."""

    period_s = 0.015

    def __init__(self) -> None:
        self._left = 3

    def __iter__(self) -> _DuckSource:
        return self

    def __next__(self) -> GloveSample:
        if not self._left:
            raise StopIteration
        self._left -= 1
        return GloveSample(0.015 * (3 - self._left), np.zeros(N_SENSORS), False)

    def close(self) -> None:
        self._left = 0

    def __enter__(self) -> _DuckSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _NoClose:
    period_s = 0.015

    def __iter__(self):
        return iter(())

    def __next__(self) -> GloveSample:
        raise StopIteration


def test_the_protocol_accepts_any_object_with_its_members_and_only_those():
    duck: GloveStream = _DuckSource()
    assert isinstance(duck, GloveStream) and not isinstance(duck, GloveSource)
    assert _first_sample(duck).t == pytest.approx(0.015)
    assert not isinstance(_NoClose(), GloveStream)
    assert not isinstance(iter([]), GloveStream)
