"""The CyberGlove II record parser: framing, resync after garbage and torn records, any chunking."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from glove.cyberglove.protocol import (
    ERROR_CODES,
    STATUS_BUTTON,
    STATUS_PLUGGED,
    ErrorReply,
    RawRecord,
    RecordParser,
    encode_record,
    min_period_s,
    period_command,
    period_words,
    record_length,
    status_command,
)
from glove.errors import GloveValueError
from glove.layout import N_SENSORS

sensor_bytes = st.binary(min_size=N_SENSORS, max_size=N_SENSORS).filter(lambda b: 0 not in b)
statuses = st.sampled_from([STATUS_PLUGGED, STATUS_PLUGGED | STATUS_BUTTON])
# garbage that cannot start a record or an error reply (a header byte in garbage is
# indistinguishable from a torn record; that case has its own test)
clean_garbage = st.binary(max_size=40).map(lambda b: bytes(c for c in b if c not in b"SGe"))


def _chunks(data: bytes, cuts: list[int]) -> list[bytes]:
    cuts = sorted({c % (len(data) + 1) for c in cuts})
    bounds = [0, *cuts, len(data)]
    return [data[a:b] for a, b in zip(bounds, bounds[1:], strict=False)]


def _feed_all(parser: RecordParser, chunks: list[bytes]) -> list:
    out = []
    for c in chunks:
        out += parser.feed(c)
    return out


def test_record_layout_with_and_without_status_byte():
    raw = bytes(range(1, 23))
    assert encode_record(raw, STATUS_PLUGGED) == b"S" + raw + b"\x01\x00"
    assert encode_record(raw, None, b"G") == b"G" + raw + b"\x00"
    assert record_length(True) == 25 and record_length(False) == 24


def test_period_command_for_15_ms_is_t_1728_1():
    assert period_command(0.015) == b"t 1728 1\r"
    assert period_words(0.015) == (1728, 1)
    w1, w2 = period_words(2.0)  # too long for one 16-bit word
    assert w2 > 1 and w1 * w2 == 230400
    assert status_command(True) == b"u 1\r" and status_command(False) == b"u 0\r"
    assert min_period_s(True) == pytest.approx(250 / 115200)


@pytest.mark.parametrize("bad", [0, -0.015, float("nan"), float("inf"), "x"])
def test_period_must_be_positive_and_finite(bad):
    with pytest.raises(GloveValueError, match="period_s must be a positive number of seconds"):
        period_words(bad)


def test_encode_refuses_a_zero_sensor_byte_and_wrong_length():
    raw = np.full(N_SENSORS, 5)
    raw[3] = 0
    with pytest.raises(GloveValueError, match=r"sensor byte 3 is 0; sensor bytes are 1-255"):
        encode_record(raw)
    with pytest.raises(GloveValueError, match=r"a record needs 22 sensor bytes, got shape \(21,\)"):
        encode_record(np.ones(21, int))


def test_one_record_parses_with_button_and_plugged_bits():
    raw = bytes(range(1, 23))
    p = RecordParser()
    (rec,) = p.feed(encode_record(raw, STATUS_PLUGGED | STATUS_BUTTON))
    assert rec == RawRecord("S", raw, STATUS_PLUGGED | STATUS_BUTTON, 0)
    assert rec.button and rec.plugged
    assert np.array_equal(rec.raw_array(), np.arange(1, 23))
    assert p.dropped_bytes == 0 and p.dropped_records == 0 and p.pending == 0


def test_unplugged_status_is_reported_not_dropped():
    (rec,) = RecordParser().feed(encode_record(bytes([9] * 22), 0))
    assert not rec.plugged and not rec.button


@pytest.mark.parametrize("code", sorted(ERROR_CODES))
def test_error_replies_are_events(code):
    p = RecordParser()
    out = p.feed(
        encode_record(bytes([7] * 22), 1) + b"e" + code.encode() + encode_record(bytes([8] * 22), 1)
    )
    assert [type(e) for e in out] == [RawRecord, ErrorReply, RawRecord]
    assert out[1].code == code and out[1].meaning == ERROR_CODES[code]
    assert p.dropped_bytes == 0


def test_e_followed_by_an_unknown_code_is_garbage():
    p = RecordParser()
    out = p.feed(b"ex" + encode_record(bytes([7] * 22), 1))
    assert len(out) == 1 and isinstance(out[0], RawRecord)
    assert p.dropped_bytes == 2 and p.dropped_records == 0


def test_torn_record_is_counted_once_and_flags_the_next_record():
    a, b = bytes([10] * 22), bytes([20] * 22)
    stream = encode_record(a, 1)[:11] + encode_record(b, 1)
    p = RecordParser()
    (rec,) = p.feed(stream)
    assert rec.raw == b and rec.lost_before == 1
    assert p.dropped_records == 1 and p.dropped_bytes == 11


def test_torn_record_whose_body_holds_error_lookalike_bytes_is_not_an_error():
    # sensor values 101 ('e') then 103 ('g') inside a torn record must not read as "eg"
    torn = encode_record(bytes([101, 103] * 11), 1)[:15]
    p = RecordParser()
    out = p.feed(torn + encode_record(bytes([5] * 22), 1))
    assert [type(e) for e in out] == [RawRecord] and out[0].lost_before == 1


def test_finish_drops_a_record_torn_at_the_end():
    p = RecordParser()
    p.feed(encode_record(bytes([3] * 22), 1) + b"S\x05\x05")
    assert p.pending == 3
    p.finish()
    assert p.pending == 0 and p.dropped_bytes == 3 and p.dropped_records == 1


def test_without_status_byte_records_are_24_bytes():
    p = RecordParser(status_byte=False)
    (rec,) = p.feed(encode_record(bytes([4] * 22), None))
    assert rec.status is None and rec.plugged and not rec.button


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(sensor_bytes, statuses, clean_garbage), min_size=1, max_size=12),
    st.lists(st.integers(min_value=0, max_value=10_000), max_size=20),
)
def test_records_survive_any_chunking_and_clean_garbage(items, cuts):
    stream = b"".join(g + encode_record(raw, s) for raw, s, g in items)
    p = RecordParser()
    out = _feed_all(p, _chunks(stream, cuts))
    assert [(r.raw, r.status) for r in out] == [(raw, s) for raw, s, _ in items]
    assert all(r.lost_before == 0 for r in out)
    assert p.dropped_bytes == sum(len(g) for _, _, g in items)
    assert p.dropped_records == 0 and p.pending == 0


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(
            sensor_bytes,
            statuses,
            st.booleans(),
            st.integers(min_value=1, max_value=24),
            clean_garbage,
        ),
        min_size=1,
        max_size=12,
    ),
    st.lists(st.integers(min_value=0, max_value=10_000), max_size=20),
)
def test_torn_records_are_dropped_and_every_whole_record_is_recovered(items, cuts):
    """Each item: a whole record, maybe preceded by a torn prefix of another record and garbage."""
    stream = b""
    expected = []
    torn_bytes = 0
    for raw, status, tear, cut, garbage in items:
        if tear:
            # garbage with a 0 where the torn record's terminator (or status) is due would complete
            # it into a whole record (status 0: unplugged), which the glove cannot tell apart
            assume(0 not in garbage[: record_length(True) - cut])
            prefix = encode_record(bytes(reversed(raw)), status)[:cut]
            stream += prefix
            torn_bytes += len(prefix)
        stream += garbage + encode_record(raw, status)
        expected.append((raw, 1 if tear else 0))
    p = RecordParser()
    out = _feed_all(p, _chunks(stream, cuts))
    assert [(r.raw, r.lost_before) for r in out] == expected
    assert p.dropped_records == sum(t for _, _, t, _, _ in items)
    assert p.dropped_bytes == torn_bytes + sum(len(g) for *_, g in items)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=400), st.lists(st.integers(min_value=0, max_value=10_000), max_size=20))
def test_arbitrary_bytes_never_crash_and_every_byte_is_accounted_for(data, cuts):
    p = RecordParser()
    out = _feed_all(p, _chunks(data, cuts))
    n_rec = sum(isinstance(e, RawRecord) for e in out)
    n_err = sum(isinstance(e, ErrorReply) for e in out)
    assert p.dropped_bytes + n_rec * p.record_length + 2 * n_err + p.pending == len(data)
    assert all(0 not in r.raw and len(r.raw) == N_SENSORS for r in out if isinstance(r, RawRecord))
    p.finish()
    assert p.dropped_bytes + n_rec * p.record_length + 2 * n_err == len(data)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200), st.lists(st.tuples(sensor_bytes, statuses), min_size=1, max_size=5))
def test_arbitrary_garbage_then_records_resyncs(garbage, records):
    """Whatever came before, once a record ends cleanly the following records all parse."""
    sync = encode_record(bytes([1] * 22), 1)
    stream = garbage + sync + sync + b"".join(encode_record(r, s) for r, s in records)
    out = [e for e in RecordParser().feed(stream) if isinstance(e, RawRecord)]
    assert [(r.raw, r.status) for r in out[-len(records) :]] == list(records)


def _account(p: RecordParser, out: list, n_bytes: int) -> tuple[int, int]:
    """Every byte is a record, an error reply, dropped or pending; (records, error replies)."""
    n_rec = sum(isinstance(e, RawRecord) for e in out)
    n_err = sum(isinstance(e, ErrorReply) for e in out)
    assert p.dropped_bytes + n_rec * p.record_length + 2 * n_err + p.pending == n_bytes
    assert all(0 not in r.raw and len(r.raw) == N_SENSORS for r in out if isinstance(r, RawRecord))
    return n_rec, n_err


@pytest.mark.slow
def test_a_hundred_thousand_fuzzed_records_never_crash_and_every_byte_is_accounted_for():
    # the fault campaign: 1 000 streams of 100 records each, every record intact, bit-flipped,
    # torn, preceded by garbage or replaced by an error reply, fed in random chunks
    rng = np.random.default_rng(2026)
    records = intact = 0
    for _ in range(1000):
        parts = []
        for _ in range(100):
            raw = bytes(rng.integers(1, 256, N_SENSORS, dtype=np.uint8))
            rec = bytearray(encode_record(raw, int(rng.integers(0, 4))))
            kind = int(rng.integers(0, 6))
            if kind == 1:  # one to three flipped bytes
                for i in rng.integers(0, len(rec), int(rng.integers(1, 4))):
                    rec[i] ^= int(rng.integers(1, 256))
            elif kind == 2:  # torn
                rec = rec[: int(rng.integers(1, len(rec)))]
            elif kind == 3:  # garbage first
                rec = (
                    bytearray(rng.integers(0, 256, int(rng.integers(1, 40)), dtype=np.uint8)) + rec
                )
            elif kind == 4:  # an error reply instead
                rec = bytearray(b"e" + bytes([int(rng.choice(list(b"gs?")))]))
            intact += kind in (0, 3)
            parts.append(bytes(rec))
        stream = b"".join(parts)
        cuts = sorted(int(c) for c in rng.integers(0, len(stream) + 1, int(rng.integers(0, 50))))
        p = RecordParser()
        out = _feed_all(p, _chunks(stream, cuts))
        n_rec, _ = _account(p, out, len(stream))
        p.finish()
        assert p.pending == 0
        records += 100
        assert n_rec >= 0
    assert records == 100_000 and intact > 30_000


@pytest.mark.slow
def test_a_hundred_thousand_random_byte_streams_never_crash_and_every_byte_is_accounted_for():
    # 100 000 streams of 1 to 400 random bytes (20 MB in all), with or without the status byte
    rng = np.random.default_rng(7)
    total = 0
    for k in range(100_000):
        data = rng.integers(0, 256, int(rng.integers(1, 401)), dtype=np.uint8).tobytes()
        cuts = sorted(int(c) for c in rng.integers(0, len(data) + 1, int(rng.integers(0, 8))))
        p = RecordParser(status_byte=bool(k % 2))
        out = _feed_all(p, _chunks(data, cuts))
        _account(p, out, len(data))
        total += len(data)
    assert total > 19_000_000
