"""Shared helpers for the glove tests: a hypothesis strategy for recordings, an exact comparison,
a small recording, and damaged copies of a file for the file-format tests."""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Literal

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from glove.calibration import Calibration
from glove.gaps import Gap, StreamGaps
from glove.io.recording import NO_LABEL, Phase, Recording
from glove.layout import N_SENSORS

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
NO_SURROGATES: tuple[Literal["Cs"]] = ("Cs",)  # lone surrogates cannot be written as UTF-8 JSON
class_name = st.text(st.characters(exclude_categories=NO_SURROGATES), min_size=1, max_size=8)


seconds = st.floats(0, 1e6, allow_nan=False)
counts = st.integers(0, 10**6)
stream_gaps = st.builds(
    StreamGaps,
    count=counts,
    silences=counts,
    longest_s=seconds,
    total_s=seconds,
    records_lost=counts,
    first=st.lists(st.builds(Gap, counts, finite, seconds, counts, st.booleans()), max_size=3).map(
        tuple
    ),
)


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
            st.dictionaries(
                st.text(max_size=5),
                st.integers(-(2**63) + 1, 2**63 - 1) | st.text(max_size=5),
                max_size=3,
            )
        ),
        gaps=draw(st.none() | stream_gaps),
    )


def assert_recordings_equal(a: Recording, b: Recording) -> None:
    """Every array bit for bit (dtype included) and every header field."""
    for k in ("t", "angles", "button", "label", "phase", "user"):
        x, y = getattr(a, k), getattr(b, k)
        assert x.dtype == y.dtype, k
        assert x.shape == y.shape, k
        assert x.tobytes() == y.tobytes(), k
    assert (a.raw is None) == (b.raw is None)
    if a.raw is not None and b.raw is not None:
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


def damaged_copies(data: bytes, n: int, *, seed: int) -> Iterator[tuple[str, bytes]]:
    """``n`` seeded mutants of an ``.npz`` file's bytes; yields ``(what was done, mutant)``.

    A third each: the file truncated; one to three bytes of the file XOR-flipped (mostly caught by
    the zip CRCs); one to three bytes of one member flipped, or the member truncated, and the
    archive re-zipped with correct CRCs, so the damage reaches the ``.npy`` and JSON header parsers.
    """
    rng = np.random.default_rng(seed)
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        members = {i.filename: z.read(i) for i in z.infolist()}
    names = sorted(members)
    for _ in range(n):
        kind = int(rng.integers(0, 3))
        if kind == 0:
            cut = int(rng.integers(0, len(data)))
            yield f"truncated to {cut} bytes", data[:cut]
        elif kind == 1:
            yield _flip(data, rng, "file")
        else:
            name = names[int(rng.integers(0, len(names)))]
            if rng.random() < 0.25:
                cut = int(rng.integers(0, len(members[name]) + 1))
                what, payload = f"member {name} truncated to {cut} bytes", members[name][:cut]
            else:
                what, payload = _flip(members[name], rng, f"member {name}")
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w") as z:
                for k, v in members.items():
                    z.writestr(k, payload if k == name else v)
            yield what, buf.getvalue()


def _flip(data: bytes, rng: np.random.Generator, what: str) -> tuple[str, bytes]:
    buf = bytearray(data)
    at = sorted(int(i) for i in rng.integers(0, len(data), int(rng.integers(1, 4))))
    for i in at:
        buf[i] ^= int(rng.integers(1, 256))
    return f"{what}: bytes {at} flipped", bytes(buf)


def assert_damage_is_refused(
    data: bytes,
    load: Callable[[Path], object],
    error: type[Exception],
    tmp: Path,
    *,
    n: int,
    seed: int,
) -> int:
    """Load every mutant of ``data``: each loads or raises ``error`` naming the file.

    Returns how many were refused.

    Any other exception (a traceback from NumPy, zipfile, zlib or json) fails the test.
    """
    refused = 0
    path = tmp / "damaged.npz"
    for what, mutant in damaged_copies(data, n, seed=seed):
        path.write_bytes(mutant)
        try:
            load(path)
        except error as exc:
            assert str(exc).startswith(str(path)), f"{what}: {exc}"
            refused += 1
        except Exception as exc:  # noqa: BLE001 - the point: nothing else may escape
            raise AssertionError(f"{what}: {type(exc).__name__}: {exc}") from exc
    return refused


def assert_same_file_but_its_digest(new: Path, old: Path) -> None:
    """``new`` is ``old`` (written before content digests) plus its SHA-256 digest: the same
    members bit for bit, the same header text with ``"sha256"`` appended, and the digest right."""
    from glove.io.archive import content_digest

    with np.load(new) as a, np.load(old) as b:
        assert sorted(a.files) == sorted(b.files)
        new_arrays = {k: a[k] for k in a.files}
        old_arrays = {k: b[k] for k in b.files}
    old_text = old_arrays.pop("header").tobytes()
    header = json.loads(new_arrays.pop("header").tobytes())
    for k, v in old_arrays.items():
        assert new_arrays[k].dtype == v.dtype and new_arrays[k].tobytes() == v.tobytes(), k
    digest = content_digest(header, new_arrays)
    assert header.pop("sha256") == digest
    expected = old_text[:-1] + b', "sha256": "' + digest.encode() + b'"}'
    with np.load(new) as a:
        assert a["header"].tobytes() == expected


def flipped_bytes(data: bytes, n: int, *, seed: int) -> Iterator[bytes]:
    """``n`` seeded mutants of a text file's bytes, one to three bits flipped in each."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        b = bytearray(data)
        for _ in range(int(rng.integers(1, 4))):
            b[int(rng.integers(0, len(b)))] ^= 1 << int(rng.integers(0, 8))
        yield bytes(b)


def assert_flips_are_refused(
    data: bytes,
    load: Callable[[Path], object],
    error: type[Exception] | tuple[type[Exception], ...],
    path: Path,
    *,
    n: int,
    seed: int,
    where: str | None = None,
) -> int:
    """Load every byte-flipped mutant of ``data`` written to ``path``: each loads or raises
    ``error`` on one line naming the file (starting with ``where`` when given). Returns how many
    were refused; any other exception fails the test."""
    refused = 0
    for mutant in flipped_bytes(data, n, seed=seed):
        path.write_bytes(mutant)
        try:
            load(path)
        except error as exc:
            msg = str(exc)
            named = msg.startswith(where) if where else str(path) in msg
            assert named and "\n" not in msg, msg
            refused += 1
        except Exception as exc:  # noqa: BLE001 - the point: nothing else may escape
            raise AssertionError(f"{mutant!r:.300}: {type(exc).__name__}: {exc}") from exc
    return refused
