"""``glove-teleop info``: the summary of .npz, .csv and interrupted recordings."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from glove.datasets.uc2017 import load_uc2017, to_recording  # noqa: E402
from glove.io.csv_io import save_csv  # noqa: E402
from glove.io.recording import Recording  # noqa: E402
from glove.io.recording_writer import RecordingWriter  # noqa: E402
from teleop.cli.main import main  # noqa: E402
from tests.support.glove_fixtures import simple_recording


def _jittery(tmp_path) -> Path:
    base = simple_recording(100)
    t = base.t.copy()
    t[50:] += 0.045  # 3 periods missing before sample 50
    t[10] += 0.002
    rec = Recording(
        t=t,
        angles=base.angles,
        button=base.button,
        label=base.label,
        phase=base.phase,
        user=np.r_[np.full(60, 1), np.full(40, 2)],
        class_names=base.class_names,
        calibration=base.calibration,
        source="test",
        raw=base.raw,
        dropped_bytes=7,
        dropped_records=3,
    )
    return rec.save(tmp_path / "j.npz")


def test_summary_fields(tmp_path, capsys):
    path = _jittery(tmp_path)
    assert main(["info", str(path), "--json", str(tmp_path / "s.json")]) == 0
    s = json.loads((tmp_path / "s.json").read_text())
    assert s["samples"] == 100
    assert s["duration_s"] == pytest.approx(99 * 0.015 + 0.045)
    assert s["period_s"] == 0.015 and s["measured_period_s"] == pytest.approx(0.015)
    dt = np.diff(np.load(path)["t"])
    assert s["jitter_s"] == pytest.approx(float(np.std(dt)))
    assert s["gaps"]["count"] == 1 and s["gaps"]["missing_periods"] == 3
    assert s["gaps"]["first"] == [
        {"index": 50, "t_s": pytest.approx(50 * 0.015 + 0.045), "step_s": pytest.approx(0.06)}
    ]
    assert s["classes"] == {"fist": 50, "open": 25} and s["unlabelled"] == 25
    assert s["users"] == {"1": 60, "2": 40}
    assert s["phases"] == {"HOLD": 75, "TRANSITION": 25}
    assert (s["dropped_bytes"], s["dropped_records"]) == (7, 3)
    assert s["has_raw"] and s["button_pressed"] == 50
    out = capsys.readouterr().out
    assert "samples    100\n" in out
    assert "classes    2: fist: 50, open: 25; unlabelled: 25" in out
    assert "users      1: 60, 2: 40" in out
    assert "dropped    7 bytes, 3 records" in out


def test_csv_gives_the_same_summary_as_npz(tmp_path, capsys):
    path = _jittery(tmp_path)
    from glove.io.recording import load_recording

    csv_path = save_csv(load_recording(path), tmp_path / "j.csv")
    main(["info", str(path), "--json", str(tmp_path / "a.json")])
    main(["info", str(csv_path), "--json", str(tmp_path / "b.json")])
    a = json.loads((tmp_path / "a.json").read_text())
    b = json.loads((tmp_path / "b.json").read_text())
    a.pop("file"), b.pop("file")
    assert a == b


def _interrupted(tmp_path):
    """The .partial folder of a writer that "died" after 35 samples: 3 chunks of 10 flushed, 5
    samples lost."""
    w = RecordingWriter(tmp_path / "r.npz", chunk_samples=10)
    for s in simple_recording(35).samples():
        w.append(s)
    return tmp_path / "r.npz.partial"


def test_interrupted_recording_is_summarised_and_recovered(tmp_path, capsys):
    partial = _interrupted(tmp_path)
    assert main(["info", str(partial), "--recover", str(tmp_path / "r.npz")]) == 0
    out = capsys.readouterr().out
    assert "(recovered from an interrupted recording)" in out and "samples    30\n" in out
    assert "recovered  30 samples written to" in out
    assert main(["info", str(tmp_path / "r.npz")]) == 0
    assert main(["info", str(tmp_path / "r.npz"), "--recover", str(tmp_path / "z.npz")]) == 2
    assert "--recover is for an interrupted recording's .partial folder" in capsys.readouterr().err


def test_a_damaged_chunk_is_named_and_the_chunks_after_it_recovered(tmp_path, capsys):
    partial = _interrupted(tmp_path)
    (partial / "chunk-000001.npz").write_bytes(b"PK\x03\x04 cut short")
    assert main(["info", str(partial), "--recover", str(tmp_path / "r.npz")]) == 0
    out = capsys.readouterr().out
    assert "samples    20\n" in out and "gaps       1 " in out
    assert "damaged    1 of 3 chunks skipped (their samples are lost): chunk-000001.npz" in out


def test_bad_file_exits_2_with_one_line_and_leaves_it_untouched(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a recording")
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert (
        err
        == f"glove-teleop info: error: {bad}: not a readable .npz recording (not a zip archive)\n"
    )
    assert bad.read_bytes() == b"not a recording"
    assert main(["info", str(tmp_path / "missing.npz")]) == 2
    assert "no such recording file" in capsys.readouterr().err
    assert main(["info", str(_jittery(tmp_path)), "--json", str(tmp_path / "no" / "s.json")]) == 2
    assert "--json" in capsys.readouterr().err


def test_uc2017_snapshots(tmp_path, capsys):
    path = to_recording(load_uc2017()).save(tmp_path / "uc.npz")
    assert main(["info", str(path), "--json", str(tmp_path / "u.json")]) == 0
    s = json.loads((tmp_path / "u.json").read_text())
    assert s["samples"] == 2160 and len(s["classes"]) == 24 and set(s["classes"].values()) == {90}
    assert s["users"] == {"1": 600, "2": 600, "3": 360, "4": 240, "5": 240, "6": 120}
    assert "kind       snapshots" in capsys.readouterr().out


def test_empty_recording(tmp_path, capsys):
    path = Recording(t=[], angles=np.zeros((0, 22)), button=[]).save(tmp_path / "e.npz")
    assert main(["info", str(path), "--json", str(tmp_path / "e.json")]) == 0
    s = json.loads((tmp_path / "e.json").read_text())
    assert s["samples"] == 0 and s["measured_period_s"] is None and s["gaps"]["count"] == 0


def test_out_of_range_angles_and_repeated_timestamps_are_reported(tmp_path, capsys):
    base = simple_recording(20)
    angles = base.angles.copy()
    angles[3, 21] = 500.0  # wrist yaw far beyond -25..35 deg
    angles[7, 0] = -1e3
    angles[8, 0] = 70.0 + 0.2 * 90  # within the 25 % margin: not bad
    t = base.t.copy()
    t[5] = t[4]
    rec = Recording(t=t, angles=angles, button=base.button)
    path = rec.save(tmp_path / "b.npz")
    assert main(["info", str(path), "--json", str(tmp_path / "b.json")]) == 0
    s = json.loads((tmp_path / "b.json").read_text())
    assert s["out_of_range"]["samples"] == 2
    assert s["out_of_range"]["channels"] == {"thumb_rot": 1, "wrist_yaw": 1}
    assert s["repeated_t"] == 1
    assert (
        "bad        2 samples with an angle out of range (thumb_rot: 1, wrist_yaw: 1); 1 repeated"
        in capsys.readouterr().out
    )


def test_an_old_file_says_its_gaps_were_not_recorded_not_zero(tmp_path, capsys):
    old = Path(__file__).parents[1] / "glove" / "io" / "data" / "recording_v1.npz"
    assert main(["info", str(old), "--json", str(tmp_path / "o.json")]) == 0
    assert (
        "gaps seen  not recorded (a file from before gaps were counted, or a source that does "
        "not count them)\n" in capsys.readouterr().out
    )
    assert json.loads((tmp_path / "o.json").read_text())["stream_gaps"] is None


def test_gaps_counted_while_recording_are_printed(tmp_path, capsys):
    import dataclasses

    from glove.gaps import Gap, StreamGaps

    gaps = StreamGaps(
        3,
        1,
        0.312,
        0.342,
        2,
        (
            Gap(150, 2.265, 0.015, 1, False),
            Gap(199, 3.0, 0.312, 0, True),
            Gap(298, 4.5, 0.015, 1, False),
        ),
    )
    path = dataclasses.replace(simple_recording(400), gaps=gaps).save(tmp_path / "g.npz")
    assert main(["info", str(path)]) == 0
    assert (
        "gaps seen  3 while recording (1 silence; 2 records lost, torn or garbled); longest "
        "0.312 s before sample 199 (t=3.000 s), total 0.342 s\n" in capsys.readouterr().out
    )
    none = dataclasses.replace(simple_recording(40), gaps=StreamGaps())
    assert main(["info", str(none.save(tmp_path / "n.npz"))]) == 0
    assert "gaps seen  0 while recording (0 silences; 0 records lost, torn or garbled)\n" in (
        capsys.readouterr().out
    )


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_a_fifo_given_as_the_recording_exits_2_without_hanging(tmp_path, capsys, suffix):
    import os

    fifo = tmp_path / f"pipe{suffix}"
    os.mkfifo(fifo)
    assert main(["info", str(fifo)]) == 2  # before: the read blocked forever
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{fifo}: is not a regular file (a FIFO" in err


def test_evaluate_refuses_a_fifo_model_with_exit_2(tmp_path, capsys):
    import os

    fifo = tmp_path / "m.npz"
    os.mkfifo(fifo)
    data = simple_recording(20).save(tmp_path / "r.npz")
    assert main(["evaluate", "--model", str(fifo), "--data", str(data)]) == 2
    assert f"{fifo}: is not a regular file (a FIFO" in capsys.readouterr().err
