"""The recording in a real browser: ``scripts/check_viewer.py`` judges a screenshot of Rerun's web
viewer. Fast: the judgement on made-up screenshots. Slow: the demo's recording (``demo --task
pick-place``) served with ``rerun --web-viewer`` and rendered in headless Chromium (software GL:
30-40 s), as ``make check-viewer`` does with ``out/demo.rrd``."""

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


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs chromium")
def test_the_demos_recording_renders_in_the_web_viewer(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT), RERUN_ANALYTICS="false")
    demo = [sys.executable, "-m", "teleop.cli.main", "demo", "--task", "pick-place"]
    subprocess.run([*demo, "--out", str(tmp_path), "--quiet"], check=True, env=env, cwd=ROOT)
    rrd = tmp_path / "demo.rrd"
    shot = tmp_path / "viewer.png"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "check_viewer.py"), str(rrd), "--out", str(shot)],
        capture_output=True,
        text=True,
        env=env,
        timeout=400,
    )
    assert proc.returncode == 0, proc.stderr
    assert "viewer rendered" in proc.stdout
    cv = _script("check_viewer")
    ok, why = cv.judge(cv.decode_png(shot.read_bytes()))
    assert ok, why
