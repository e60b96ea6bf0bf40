"""Tests of spotting/evaluation/stream_metrics.py: event-level stream metrics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.io.recording import NO_LABEL, Phase, Recording
from glove.layout import N_SENSORS, SAMPLE_PERIOD_S
from spotting.errors import TrainingDataError
from spotting.evaluation.events import Outcome
from spotting.evaluation.stream_metrics import StreamMetrics, stream_metrics

GESTURES = ("G1", "G2", "G3", "G4")


def make_stream(segments, *, users=None):
    """A labelled recording from (label or None, Phase, n_samples) segments."""
    labels, phases = [], []
    for lab, ph, n in segments:
        labels += [lab] * n
        phases += [int(ph)] * n
    n = len(labels)
    names = sorted({x for x in labels if x is not None})
    code = np.array([NO_LABEL if x is None else names.index(x) for x in labels], np.int16)
    return Recording(
        t=np.arange(n) * SAMPLE_PERIOD_S,
        angles=np.zeros((n, N_SENSORS)),
        button=np.zeros(n, bool),
        label=code,
        phase=np.array(phases, np.uint8),
        user=np.zeros(n, np.int32) if users is None else users,
        class_names=tuple(names),
        source="test",
    )


def perfect(rec: Recording, delay: int = 0) -> list[str | None]:
    """Decisions equal to the held gesture during holds (shifted by ``delay`` samples)."""
    out: list[str | None] = [None] * len(rec)
    phase = np.asarray(rec.phase)
    for i in range(len(rec)):
        if phase[i] == Phase.HOLD and i + delay < len(rec):
            out[i + delay] = rec.label_of(i)
    return out


# A sequence of holds separated by transitions: (gesture, hold length, transition length after it).
seq_strategy = st.lists(
    st.tuples(st.sampled_from(GESTURES), st.integers(8, 30), st.integers(1, 12)),
    min_size=1,
    max_size=12,
)


def stream_from(seq):
    segs = [(None, Phase.REST, 5)]
    for g, h, tr in seq:
        segs += [(g, Phase.HOLD, h), (None, Phase.TRANSITION, tr)]
    return make_stream(segs)


# ------------------------------------------------------------------------------------------------
def test_perfect_decisions_score_all_correct_with_zero_latency():
    rec = stream_from([("G1", 20, 5), ("G2", 20, 5), ("G3", 20, 5)])
    m = stream_metrics(rec, perfect(rec))
    assert m.occurrences == 3 and m.correct == 3
    assert m.mean_rr_pct == 100.0 and m.n_insertions == 0 and m.spurious_switches == 0
    assert m.latencies_ms.tolist() == [0.0, 0.0, 0.0]


def test_substitution_deletion_and_correct_are_told_apart():
    rec = stream_from([("G1", 20, 5), ("G2", 20, 5), ("G3", 20, 5)])
    dec = perfect(rec)
    s2 = [i for i in range(len(rec)) if rec.label_of(i) == "G2"]
    s3 = [i for i in range(len(rec)) if rec.label_of(i) == "G3"]
    for i in s2:
        dec[i] = "G4"  # G2 replaced by G4 → substitution
    for i in s3:
        dec[i] = None  # G3 never reported → deletion
    m = stream_metrics(rec, dec, gestures=GESTURES[:3])
    outcome = {h.gesture: h.outcome for h in m.holds}
    assert outcome == {"G1": Outcome.CORRECT, "G2": Outcome.SUBSTITUTION, "G3": Outcome.DELETION}
    assert m.holds[1].reported == "G4"
    assert m.substitution_pairs() == {("G2", "G4"): 1}
    pg = m.per_gesture
    assert (pg["G1"].rr_pct, pg["G2"].rr_pct, pg["G3"].rr_pct) == (100.0, 0.0, 0.0)
    assert m.mean_rr_pct == pytest.approx(100.0 / 3)
    assert m.n_insertions == 0  # the G4 report started inside a hold: not an insertion


def test_correct_wins_over_a_wrong_report_in_the_same_hold_which_is_a_spurious_switch():
    rec = stream_from([("G1", 20, 5)])
    dec = perfect(rec)
    first = next(i for i in range(len(rec)) if rec.label_of(i) == "G1")
    dec[first + 10] = "G2"
    m = stream_metrics(rec, dec)
    assert m.holds[0].outcome is Outcome.CORRECT
    # G2 starts (1) and G1 restarts after it (1): two reports beyond the expected one.
    assert m.spurious_switches == 2


def test_flicker_inside_a_hold_counts_as_a_spurious_switch():
    rec = stream_from([("G1", 20, 5)])
    dec = perfect(rec)
    first = next(i for i in range(len(rec)) if rec.label_of(i) == "G1")
    dec[first + 5] = None
    m = stream_metrics(rec, dec)
    assert m.holds[0].outcome is Outcome.CORRECT and m.spurious_switches == 1


def test_insertion_only_for_reports_outside_holds_matching_neither_neighbour():
    rec = stream_from([("G1", 20, 10), ("G2", 20, 10), ("G3", 20, 5)])
    dec = perfect(rec)
    trans = [i for i in range(len(rec)) if rec.phase[i] == Phase.TRANSITION]
    # First transition (G1→G2): a G1 tail and an early G2 are fine; a G4 is an insertion.
    dec[trans[0]] = "G1"
    dec[trans[3]] = "G4"
    dec[trans[8]] = "G2"
    dec[trans[9]] = "G2"
    m = stream_metrics(rec, dec, gestures=GESTURES)
    assert [(x.gesture, x.previous, x.next) for x in m.insertions] == [("G4", "G1", "G2")]
    assert m.insertion_pairs() == {"G1->G2": {"G4": 1}}
    assert m.insertions_per_1000 == pytest.approx(1000.0 / 3)
    assert m.mean_rr_pct == 100.0


def test_an_early_report_continuing_into_the_hold_has_zero_latency_and_no_spurious_switch():
    rec = stream_from([("G1", 20, 10), ("G2", 20, 5)])
    dec = perfect(rec)
    g2 = [i for i in range(len(rec)) if rec.label_of(i) == "G2"]
    for i in range(g2[0] - 3, g2[0]):
        dec[i] = "G2"
    m = stream_metrics(rec, dec)
    assert m.holds[1].latency_ms == 0.0 and m.spurious_switches == 0 and m.n_insertions == 0


def test_accepts_spot_like_objects_and_rejects_bad_decisions():
    class FakeSpot:
        def __init__(self, g):
            self.gesture = g

    rec = stream_from([("G1", 10, 3)])
    m = stream_metrics(rec, [FakeSpot(g) for g in perfect(rec)])
    assert m.correct == 1
    with pytest.raises(TrainingDataError, match=r"expected one decision per sample \(18\), got 17"):
        stream_metrics(rec, perfect(rec)[:-1])
    with pytest.raises(TrainingDataError, match=r"decision 0 is int 3; expected a gesture name"):
        stream_metrics(rec, [3] + perfect(rec)[1:])


def test_recording_without_truth_is_refused():
    rec = Recording(
        t=np.arange(5) * 0.015, angles=np.zeros((5, 22)), button=np.zeros(5, bool), source="x"
    )
    with pytest.raises(
        TrainingDataError, match="recording from 'x': the recording has no ground truth"
    ):
        stream_metrics(rec, [None] * 5)


def test_holds_of_unscored_classes_count_as_outside():
    rec = make_stream([("G1", Phase.HOLD, 10), ("NG", Phase.HOLD, 10), ("G2", Phase.HOLD, 10)])
    dec = ["G1"] * 10 + ["G3"] * 10 + ["G2"] * 10
    m = stream_metrics(rec, dec, gestures=("G1", "G2"))
    assert m.occurrences == 2 and m.correct == 2
    assert [x.gesture for x in m.insertions] == ["G3"]


def test_user_change_splits_holds_and_neighbours():
    users = np.array([1] * 12 + [2] * 12, np.int32)
    rec = make_stream(
        [
            ("G1", Phase.HOLD, 10),
            (None, Phase.TRANSITION, 2),
            ("G1", Phase.HOLD, 10),
            (None, Phase.TRANSITION, 2),
        ],
        users=users,
    )
    m = stream_metrics(rec, perfect(rec))
    assert [h.user for h in m.holds] == [1, 2]


def test_combine_pools_holds_and_to_dict_has_the_json_keys():
    rec = stream_from([("G1", 20, 5), ("G2", 20, 5)])
    a = stream_metrics(rec, perfect(rec))
    b = stream_metrics(rec, [None] * len(rec))
    m = StreamMetrics.combine([a, b])
    assert m.occurrences == 4 and m.correct == 2 and m.deletions == 2
    d = m.to_dict()
    for key in ("mean_rr", "per_gesture", "substitutions", "insertions", "deletions", "latency_ms"):
        assert key in d
    assert d["per_gesture"] == {"G1": 50.0, "G2": 50.0}
    with pytest.raises(TrainingDataError, match="at least one"):
        StreamMetrics.combine([])


# ---------------------------------------------------------------------------------- properties
@settings(max_examples=60, deadline=None)
@given(seq=seq_strategy, data=st.data())
def test_property_outcomes_partition_the_holds(seq, data):
    rec = stream_from(seq)
    dec = data.draw(
        st.lists(st.sampled_from((None,) + GESTURES), min_size=len(rec), max_size=len(rec))
    )
    m = stream_metrics(rec, dec, gestures=GESTURES)
    assert m.occurrences == len(seq)
    for g, s in m.per_gesture.items():
        assert s.correct + s.substitutions + s.deletions == s.occurrences
        assert s.occurrences == sum(1 for x in seq if x[0] == g)
    assert 0.0 <= m.overall_rr_pct <= 100.0
    assert m.spurious_switches >= 0
    # Every report start is either inside a hold or an insertion candidate: insertions cannot exceed
    # them.
    starts = sum(1 for i, d in enumerate(dec) if d is not None and (i == 0 or dec[i - 1] != d))
    assert m.n_insertions + m.spurious_switches <= starts


@settings(max_examples=60, deadline=None)
@given(seq=seq_strategy, delay=st.integers(0, 7))
def test_property_a_delayed_perfect_stream_is_all_correct_with_latency_equal_to_the_delay(
    seq, delay
):
    rec = stream_from(seq)
    m = stream_metrics(rec, perfect(rec, delay))
    assert m.mean_rr_pct == 100.0
    assert m.n_insertions == 0  # the delayed tail matches the previous gesture
    lat = m.latencies_ms
    # Back-to-back identical gestures: the tail of the previous one already covers the next hold's
    # start.
    assert np.all((np.isclose(lat, 1000 * delay * SAMPLE_PERIOD_S)) | (lat == 0.0))


@settings(max_examples=60, deadline=None)
@given(seq=seq_strategy)
def test_property_no_decision_means_all_deletions_and_nothing_else(seq):
    rec = stream_from(seq)
    m = stream_metrics(rec, [None] * len(rec))
    assert m.deletions == len(seq) and m.correct == 0 and m.substitutions == 0
    assert m.n_insertions == 0 and m.spurious_switches == 0


@settings(max_examples=60, deadline=None)
@given(seq=seq_strategy, data=st.data())
def test_property_neighbour_reports_in_transitions_never_add_insertions(seq, data):
    rec = stream_from(seq)
    dec = perfect(rec)
    base = stream_metrics(rec, dec)
    # In each transition, report the previous or the next gesture (chosen at random) on some
    # samples.
    holds = base.holds
    for k, h in enumerate(holds):
        nxt = holds[k + 1].start if k + 1 < len(holds) else len(rec)
        for i in range(h.stop, nxt):
            if data.draw(st.booleans()):
                dec[i] = (
                    h.gesture
                    if k + 1 == len(holds) or data.draw(st.booleans())
                    else holds[k + 1].gesture
                )
    m = stream_metrics(rec, dec)
    assert m.n_insertions == 0 and m.mean_rr_pct == 100.0


def test_an_insertion_is_charged_to_the_gesture_it_leads_into_for_the_trial_rr():
    rec = stream_from([("G5", 20, 10), ("G6", 20, 10), ("G7", 20, 5)])
    dec = perfect(rec)
    g6 = next(i for i in range(len(rec)) if rec.label_of(i) == "G6")
    dec[g6 - 4] = "G7"  # passes near G7 on the way from G5 to G6
    m = stream_metrics(rec, dec)
    assert m.mean_rr_pct == 100.0  # every hold was spotted
    pg = m.per_gesture
    assert pg["G6"].approach_insertions == 1 and pg["G6"].trial_rr_pct == 0.0
    assert pg["G5"].trial_rr_pct == 100.0 and pg["G7"].trial_rr_pct == 100.0
    assert m.mean_trial_rr_pct == pytest.approx(200.0 / 3)
    assert m.to_dict()["per_gesture_trial_rr"]["G6"] == 0.0
