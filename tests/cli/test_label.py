"""``glove-teleop label``: an unlabelled recording labelled from intervals gets the simulator's own
ground truth back and trains a spotter; bad intervals are one-line errors that write nothing."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from glove.io.recording import NO_LABEL, Phase, load_recording
from glove.sim.scripts import scripted
from glove.sim.simulated import population, simulate_session
from teleop.cli.main import main


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """A simulated session (its truth), the same stream without labels, and the truth's hold
    intervals as a CSV file."""
    d = tmp_path_factory.mktemp("label")
    steps = [(None, False, 0.5)] + [(g, False, 1.0) for g in ("G1", "G2", "G3", "G1", "G2", "G3")]
    truth = simulate_session(scripted(steps), population([1], seed=0)[0], seed=3)
    bare = dataclasses.replace(truth, label=None, phase=None, class_names=())
    bare_path = bare.save(d / "bare.npz")
    t, lab = np.asarray(truth.t), np.asarray(truth.label)
    hold = (np.asarray(truth.phase) == Phase.HOLD) & (lab != NO_LABEL)
    lines = ["start_s,end_s,class,phase", "# the holds of the simulated script"]
    i = 0
    while i < len(t):
        if not hold[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(t) and hold[j + 1] and lab[j + 1] == lab[i]:
            j += 1
        half = truth.period_s / 2  # interval edges between samples, as a person would mark them
        lines.append(f"{t[i] - half:.4f},{t[j] + half:.4f},{truth.class_names[lab[i]]},hold")
        i = j + 1
    intervals = d / "intervals.csv"
    intervals.write_text("\n".join(lines) + "\n")
    return {"truth": truth, "bare": bare_path, "intervals": intervals, "dir": d}


def test_labelling_gives_the_holds_back_and_the_result_trains(session, tmp_path, capsys):
    out, js = tmp_path / "labelled.npz", tmp_path / "label.json"
    rc = main(
        [
            "label",
            str(session["bare"]),
            "--intervals",
            str(session["intervals"]),
            "--out",
            str(out),
            "--json",
            str(js),
        ]
    )
    assert rc == 0
    assert capsys.readouterr().out.startswith(f"wrote {out}: ")
    rec, truth = load_recording(out), session["truth"]
    hold = (np.asarray(truth.phase) == Phase.HOLD) & (np.asarray(truth.label) != NO_LABEL)
    assert np.all(np.asarray(rec.phase)[hold] == Phase.HOLD)
    assert np.all(np.asarray(rec.phase)[~hold] == Phase.UNKNOWN)
    names = [rec.label_of(i) for i in np.flatnonzero(hold)]
    assert names == [truth.label_of(i) for i in np.flatnonzero(hold)]
    assert np.array_equal(rec.angles, truth.angles)  # the stream itself is untouched
    doc = json.loads(js.read_text())
    assert doc["labelled"] == int(hold.sum()) and set(doc["per_class"]) == {"G1", "G2", "G3"}
    model = tmp_path / "m.npz"
    assert main(["train", "--data", str(out), "--out", str(model), "--epochs", "20"]) == 0
    assert model.is_file()


@pytest.mark.parametrize(
    ("text", "extra", "msg"),
    [
        ("0.5,1.0,G1\n0.8,1.2,G2\n", [], "line 2 (0.8-1.2 s, G2) overlaps line 1"),
        ("0.5,1.0\n", [], "line 1: expected 'start_s,end_s,class[,phase]', got 2 field(s)"),
        ("0.5,x,G1\n", [], "line 1: expected start_s and end_s in seconds"),
        ("1.0,0.5,G1\n", [], "line 1: expected finite times with start_s < end_s"),
        ("0.5,1.0,G1,sleep\n", [], "line 1: phase 'sleep': expected one of hold"),
        ("0.5,1.0,G 1\n", [], "line 1: class 'G 1'"),
        ("500,501,G1\n", [], "interval of line 1 (500-501 s, G1) holds no sample"),
        ("0.5,1.0,G1\n", ["--nongesture", "NG"], "non-gesture class(es) NG are in no interval"),
        ("# nothing\n", [], "no intervals"),
    ],
)
def test_bad_intervals_are_one_line_errors_and_write_nothing(
    session, tmp_path, capsys, text, extra, msg
):
    iv, out = tmp_path / "iv.csv", tmp_path / "out.npz"
    iv.write_text(text)
    rc = main(["label", str(session["bare"]), "--intervals", str(iv), "--out", str(out), *extra])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists() and list(tmp_path.iterdir()) == [iv]


def test_an_existing_output_is_kept_unless_forced(session, tmp_path, capsys):
    out = tmp_path / "out.npz"
    out.write_bytes(b"keep me")
    argv = ["label", str(session["bare"]), "--intervals", str(session["intervals"])]
    assert main([*argv, "--out", str(out)]) == 2
    assert "file exists" in capsys.readouterr().err and out.read_bytes() == b"keep me"
    assert main([*argv, "--out", str(out), "--force", "--nongesture", "G3"]) == 0
    assert load_recording(out).meta["nongesture_classes"] == ["G3"]


def test_a_fifo_given_as_the_intervals_exits_2_without_hanging(tmp_path, capsys):
    import os

    from tests.support.glove_fixtures import simple_recording

    rec = simple_recording(20).save(tmp_path / "r.npz")
    os.mkfifo(tmp_path / "iv.csv")
    argv = [
        "label",
        str(rec),
        "--intervals",
        str(tmp_path / "iv.csv"),
        "--out",
        str(tmp_path / "o"),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "iv.csv: is not a regular file (a FIFO" in err
