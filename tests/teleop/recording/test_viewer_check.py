"""The recording in a real browser: ``scripts/check_viewer.py`` judges screenshots of Rerun's web
viewer. Fast: the judgements on made-up screenshots (the cell and plots; where the time cursor
and the loaded data are on the time bar; whether two frames settled). Slow: a short session's
recording (6 s of ``run``) served with ``rerun --web-viewer`` and rendered in headless Chromium
(software GL), as ``make check-viewer`` does with the demo's, until the whole session shows."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _screenshot(arm_at: str) -> np.ndarray:
    rng = np.random.default_rng(0)
    h, w = 400, 1000
    img = np.full((h, w, 3), 245, dtype=np.uint8)
    # "plots" and "shading": many colours, none near the arm's orange (red kept low)
    img[:, 620:] = rng.integers(0, 256, (h, w - 620, 3), dtype=np.uint8)
    img[:, 620:, 0] //= 3
    x0 = 100 if arm_at == "left" else 700
    img[100:200, x0 : x0 + 60] = (230, 110, 30)  # the arm's orange
    img[250:350, 50:550] = rng.integers(0, 256, (100, 500, 3), dtype=np.uint8)
    img[250:350, 50:550, 0] //= 3
    return img


def test_the_judgement_wants_the_cell_left_and_plots_right():
    cv = _script("check_viewer")
    ok, why = cv.judge(_screenshot("left"))
    assert ok, why
    assert "in the 3D view on the left" in why
    ok, why = cv.judge(_screenshot("right"))  # the default layout's thumbnail elsewhere
    assert not ok, why
    blank = np.full((400, 1000, 3), 30, dtype=np.uint8)
    assert not cv.judge(blank)[0]


def _time_panel(cursor_x: int, data_x: int, h: int = 657, w: int = 1280) -> np.ndarray:
    """A screenshot's collapsed time panel as the viewer draws it: the bar (a thin line from
    x = 293 to 1072), the loaded data (a thick band on it up to ``data_x``), the cursor's marker
    above it at ``cursor_x``, and plot tick labels higher up."""
    img = np.full((h, w, 3), 245, dtype=np.uint8)
    img[h - 14, 293:1073] = 30
    img[h - 17 : h - 11, 293 : data_x + 1] = 30
    for k, y in enumerate(range(h - 28, h - 21)):
        img[y, cursor_x - 3 + k // 2 : cursor_x + 4 - k // 2] = 20
    for x in range(300, 1000, 120):  # the TCP plot's tick labels, above the panel
        img[h - 40 : h - 32, x : x + 14] = 40
    img[h - 18 : h - 10, 1100:1140] = 40  # the time readout, right of the bar
    return img


def test_the_time_cursor_and_the_loaded_data_are_read_off_the_time_bar():
    cv = _script("check_viewer")
    cursor, data, why = cv.time_cursor(_time_panel(1071, 1072))
    assert cursor == pytest.approx(1.0, abs=0.01) and data == pytest.approx(1.0, abs=0.01), why
    assert cv.at_end(cursor, data)
    # a recording replayed from t = 0: the cursor a third of the way along
    cursor, data, why = cv.time_cursor(_time_panel(553, 1072))
    assert cursor == pytest.approx(260 / 779, abs=0.01), why
    assert not cv.at_end(cursor, data)
    # following a file still loading: the cursor at the end, the data half way
    cursor, data, why = cv.time_cursor(_time_panel(1071, 683))
    assert data == pytest.approx(0.5, abs=0.01) and not cv.at_end(cursor, data), why
    assert "data to 0.50" in why
    blank = np.full((657, 1280, 3), 245, dtype=np.uint8)
    assert cv.time_cursor(blank) == (None, None, "no time bar in the time panel")


def test_two_frames_settle_when_the_plots_and_time_panel_match():
    cv = _script("check_viewer")
    a = _screenshot("left")
    b = a.copy()
    b[:20, :] = 0  # the top bar's latency readout changes all the time: ignored
    assert cv.settled(a, b)
    c = a.copy()
    c[200:300, 700:900] = 0  # a plot still filling in
    assert not cv.settled(a, c)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs chromium")
def test_a_finished_session_shows_whole_in_the_web_viewer(tmp_path, small_spotter_files):
    """A 6 s session (``run`` replaying a test recording through a small spotter: every view has
    data) in the browser: rendered, then settled with the time cursor and the data at the end."""
    pytest.importorskip("websockets")
    pytest.importorskip("PIL")
    env = dict(os.environ, PYTHONPATH=str(ROOT), RERUN_ANALYTICS="false")
    rrd = tmp_path / "run.rrd"
    run = [sys.executable, "-m", "teleop.cli.main", "run", "--quiet", "--duration", "6"]
    glove = f"replay:{small_spotter_files['test']}"
    model = str(small_spotter_files["model"])
    argv = [*run, "--glove", glove, "--model", model, "--rrd", str(rrd)]
    subprocess.run(argv, check=True, env=env, cwd=ROOT, capture_output=True)
    shot = tmp_path / "viewer.png"
    check = [sys.executable, str(ROOT / "scripts" / "check_viewer.py"), str(rrd)]
    proc = subprocess.run(
        [*check, "--out", str(shot), "--timeout", "600"],
        capture_output=True,
        text=True,
        env=env,
        timeout=700,
    )
    assert proc.returncode == 0, proc.stderr
    assert "the whole session loaded, cursor at the end" in proc.stdout
    cv = _script("check_viewer")
    img = cv.decode_png(shot.read_bytes())
    ok, why = cv.judge(img)
    assert ok, why
    cursor, data, why = cv.time_cursor(img)
    assert cv.at_end(cursor, data), why
