"""Offscreen rendering of the cell (OSMesa on a headless machine) and the PNG writer."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

from teleop.sim.render import RenderError, write_png


def _read_png(path) -> np.ndarray:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, size = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n : pos + 12 + n])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF
        if kind == b"IHDR":
            size = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h = size
    rows = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + 3 * w)
    assert (rows[:, 0] == 0).all()  # filter type none on every row
    return rows[:, 1:].reshape(h, w, 3)


def test_write_png_round_trips_the_pixels(tmp_path):
    img = np.random.default_rng(0).integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    out = write_png(tmp_path / "x.png", img)
    assert np.array_equal(_read_png(out), img)


def test_write_png_refuses_a_non_rgb_array(tmp_path):
    with pytest.raises(RenderError, match=r"expected an \(H, W, 3\) uint8 image, got float64"):
        write_png(tmp_path / "x.png", np.zeros((4, 4, 3)))
    assert not (tmp_path / "x.png").exists()


_RENDER = """
from teleop.sim.cell import Cell
from teleop.sim.render import CellRenderer, RenderError
cell = Cell()
try:
    CellRenderer(cell.model, camera="nope")
except RenderError as e:
    print("ERR", e)
with CellRenderer(cell.model, width=160, height=120) as r:
    img = r.render(cell.data)
print(img.shape, img.dtype, float(img.std()), len({tuple(p) for p in img.reshape(-1, 3)[::7]}))
"""

_ORBIT = """
from teleop.sim.cell import Cell
from teleop.sim.render import CellRenderer, OrbitCamera
cell = Cell()
cam = OrbitCamera(lookat=(0.42, 0.06, 0.36), distance=1.6, azimuth=148.0, elevation=-28.0)
with CellRenderer(cell.model, width=160, height=120) as r:
    fixed = r.render(cell.data)
with CellRenderer(cell.model, width=160, height=120, camera=cam) as r:
    orbit = r.render(cell.data)
arm = lambda img: int(((img[..., 0] > 150) & (img[..., 1] < 140) & (img[..., 2] < 80)).sum())
print(arm(fixed), arm(orbit), float(orbit.std()))
"""


def test_an_orbit_camera_frames_the_arm_larger_than_the_overview_camera():
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "osmesa"))
    out = subprocess.run(
        [sys.executable, "-c", _ORBIT], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr[-2000:]
    fixed, orbit, std = out.stdout.split()
    assert int(orbit) > 1.3 * int(fixed) > 0 and float(std) > 20


def test_the_overview_camera_renders_a_picture_of_the_cell_offscreen():
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "osmesa"))
    out = subprocess.run(
        [sys.executable, "-c", _RENDER], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr[-2000:]
    err, shape = out.stdout.strip().splitlines()
    assert "no camera 'nope' in the model; cameras: ['overview']" in err
    dims, std, colours = shape.rsplit(" ", 2)
    assert dims == "(120, 160, 3) uint8"
    assert float(std) > 20 and int(colours) > 50  # a scene, not a blank or single-colour frame
