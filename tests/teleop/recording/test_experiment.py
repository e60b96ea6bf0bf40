"""Experiment recordings: a scored stream written to an .rrd, read back, errors at their samples."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from glove.io.recording import NO_LABEL, Phase, Recording
from spotting.evaluation import ErrorKind, StreamTrace, error_events, stream_metrics
from spotting.spot import Spot
from teleop.recording import RecorderError, read_rrd
from teleop.recording.experiment import stream_prefix, write_experiment

RERUN = Path(sys.executable).with_name("rerun")

# holds of G5, G6, G7, G1 (10 samples each) with 5-sample transitions between them
SEGMENTS = [
    ("G5", Phase.HOLD, 10),
    (None, Phase.TRANSITION, 5),
    ("G6", Phase.HOLD, 10),
    (None, Phase.TRANSITION, 5),
    ("G7", Phase.HOLD, 10),
    (None, Phase.TRANSITION, 5),
    ("G1", Phase.HOLD, 10),
]
CLASSES = ("G1", "G5", "G6", "G7")


def _stream() -> tuple[Recording, list[Spot]]:
    label, phase = [], []
    for g, ph, n in SEGMENTS:
        label += [NO_LABEL if g is None else CLASSES.index(g)] * n
        phase += [int(ph)] * n
    n = len(label)
    # decisions: G5 right; G7 inserted in the G5->G6 transition (sample 12); G6 deleted;
    # G1 reported while G7 is held (a substitution from sample 33); G1 right
    dec: list[str | None] = [None] * n
    dec[2:10] = ["G5"] * 8
    dec[12:14] = ["G7"] * 2
    dec[33:40] = ["G1"] * 7
    dec[47:55] = ["G1"] * 8
    spots = []
    for i, d in enumerate(dec):
        net1 = np.zeros(len(CLASSES))
        if d is not None:
            net1[CLASSES.index(d)] = 0.9
        spots.append(
            Spot(
                t=i * 0.015,
                gesture=d,
                fresh=d is not None and (i == 0 or dec[i - 1] != d),
                candidate=d,
                net1=net1,
                net2=np.array([0.1]) if d is not None else None,
            )
        )
    angles = np.tile(np.arange(22.0), (n, 1)) + np.arange(n)[:, None]
    rec = Recording(
        t=np.arange(n) * 0.015,
        angles=angles,
        button=np.zeros(n, bool),
        label=np.array(label),
        phase=np.array(phase),
        class_names=CLASSES,
        source="test",
    )
    return rec, spots


def test_error_events_are_at_the_samples_where_the_metrics_count_them():
    rec, spots = _stream()
    m = stream_metrics(rec, spots, gestures=("G5", "G6", "G7", "G1"))
    assert (m.n_insertions, m.deletions, m.substitutions) == (1, 1, 1)
    events = error_events(m)
    assert [(e.kind, e.index) for e in events] == [
        (ErrorKind.INSERTION, 12),  # where the G7 report starts
        (ErrorKind.DELETION, 24),  # the last sample of the G6 hold
        (ErrorKind.SUBSTITUTION, 33),  # the first G1 report inside the G7 hold
    ]
    assert events[0].describe() == "insertion of G7 between G5 and G6"
    assert events[2].describe() == "substitution: G1 reported while G7 was held"
    assert m.insertions[0].index == 12 and m.holds[2].reported_at == 33


def test_an_experiment_file_reads_back_with_an_insertion_at_its_sample(tmp_path):
    rec, spots = _stream()
    m = stream_metrics(rec, spots, gestures=("G5", "G6", "G7", "G1"))
    trace = StreamTrace.of(rec, spots, m, gesture_classes=CLASSES, nongesture_classes=("N1",))
    path = tmp_path / "test1.rrd"
    prefix = stream_prefix("ours", "user1")
    write_experiment(path, {prefix: trace})
    assert [p.name for p in tmp_path.iterdir()] == ["test1.rrd"]  # the .partial was renamed
    out = read_rrd(path)
    errors = out["ours/user1/errors"]
    texts = [r[0] for r in errors["TextLog:text"]]
    insertion = texts.index("insertion of G7 between G5 and G6")
    assert errors["sample"][insertion] == m.insertions[0].index == 12
    assert errors["sample"].tolist() == [12, 24, 33]
    assert [r[0] for r in errors["TextLog:level"]] == ["ERROR"] * 3
    # the truth on change, with the transitions named by their holds
    truth = out["ours/user1/truth/label"]
    assert [r[0] for r in truth["TextLog:text"]][:3] == ["G5 hold", "G5→G6 transition", "G6 hold"]
    assert truth["sample"].tolist()[:3] == [0, 10, 15]
    # the spots on change, both nets, Fig. 3's sensors
    gesture = out["ours/user1/spotting/gesture"]
    assert [r[0] for r in gesture["TextLog:text"]][:3] == ["", "G5", ""]
    assert gesture["sample"].tolist()[:3] == [0, 2, 10]
    net1 = out["ours/user1/spotting/net1"]
    assert net1["Scalars:scalars"].shape == (len(rec), len(CLASSES))
    assert out["ours/user1/spotting/net2"]["sample"].tolist() == [
        i for i, s in enumerate(spots) if s.net2 is not None
    ]
    fig3 = out["ours/user1/glove/fig3"]
    assert np.allclose(fig3["Scalars:scalars"][5], rec.angles[5, [0, 2, 9]])
    assert fig3["static:SeriesLines:names"][0].startswith("x1 ")
    assert out["ours/user1/truth/phase"]["Scalars:scalars"][10, 0] == Phase.TRANSITION
    if RERUN.exists():
        verify = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True)
        assert verify.returncode == 0, verify.stderr


def test_write_experiment_needs_streams_and_a_folder(tmp_path):
    with pytest.raises(RecorderError, match="no streams to write"):
        write_experiment(tmp_path / "x.rrd", {})
    rec, spots = _stream()
    trace = StreamTrace.of(rec, spots, stream_metrics(rec, spots), gesture_classes=CLASSES)
    with pytest.raises(RecorderError, match="folder .*nowhere does not exist"):
        write_experiment(tmp_path / "nowhere" / "x.rrd", {"a": trace})
    with pytest.raises(Exception, match="2 spots for a recording of 55 samples"):
        StreamTrace.of(rec, spots[:2], stream_metrics(rec, spots), gesture_classes=CLASSES)
