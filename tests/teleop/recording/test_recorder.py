"""The Rerun recorder: every log_* method written to an .rrd, read back, values compared."""

from __future__ import annotations

import gc
import time

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from glove.layout import CHANNEL_NAMES
from spotting.spot import Spot
from teleop.commands.command import Command
from teleop.control import JogStatus
from teleop.frames import wxyz_to_xyzw
from teleop.recording import Recorder, RecorderError, read_rrd

CELL_XML = """
<mujoco model="recorder-test">
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.5 0.5 0.5 1"/>
    <geom name="ghost" type="box" size="0.1 0.1 0.1" rgba="1 1 1 0"/>
    <body name="table" pos="1 0 0.3">
      <geom name="top" type="box" size="0.4 0.3 0.02" rgba="0.6 0.4 0.2 1"/>
    </body>
    <body name="link1" pos="0 0 0.5">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <geom name="upper" type="capsule" size="0.05 0.2" pos="0 0 0.1" rgba="1 0 0 1"/>
      <body name="link2" pos="0 0 0.4" quat="0.7071068 0.7071068 0 0">
        <joint name="j2" type="hinge" axis="0 1 0"/>
        <geom name="drum" type="cylinder" size="0.04 0.1" rgba="0 1 0 1"/>
        <geom name="ball" type="sphere" size="0.03" pos="0 0 0.1" rgba="0 0 1 0.5"/>
        <geom name="egg" type="ellipsoid" size="0.01 0.02 0.03"/>
      </body>
    </body>
    <body name="box a" pos="1 0 0.4">
      <freejoint/>
      <geom name="box a" type="box" size="0.05 0.04 0.03" rgba="0.2 0.8 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def cell():
    model = mujoco.MjModel.from_xml_string(CELL_XML)
    return model, mujoco.MjData(model)


def _rgba32(rgba):
    r, g, b, a = (int(round(c * 255)) for c in rgba)
    return (r << 24) | (g << 16) | (b << 8) | a


def test_every_log_method_reads_back(tmp_path, cell):
    model, data = cell
    path = tmp_path / "session.rrd"
    n = 23
    times = np.arange(n) * 0.015
    xpos, xquat, tcp_pos, tcp_quat = [], [], [], []
    with Recorder(path, recording_id="test-run", flush_rows=7) as rec:  # several chunks per entity
        rec.log_model(model)
        for k, t in enumerate(times):
            data.qpos[:2] = [0.05 * k, -0.03 * k]
            data.qpos[2:5] = [1.0, 0.01 * k, 0.4]
            mujoco.mj_forward(model, data)
            rec.log_bodies(t, model, data)
            xpos.append(data.xpos.copy())
            xquat.append(data.xquat.copy())
            rec.log_tcp(t, data.xpos[2], data.xquat[2])
            tcp_pos.append(data.xpos[2].copy())
            tcp_quat.append(data.xquat[2].copy())
            rec.log_glove(t, 100 + k, np.linspace(0, 21, 22) + k, k % 3 == 0)
            net2 = None if k % 2 else np.array([0.1, 0.2 * k / n])
            spot = Spot(
                t=t,
                gesture="G2" if k >= 5 else None,
                fresh=k == 5,
                candidate="G2" if k >= 3 else None,
                net1=np.array([k / n, 0.5, 0.0]),
                net2=net2,
            )
            rec.log_spot(t, spot, net1_names=["G1", "G2", "G3"], net2_names=["N1", "N2"])
            rec.log_command(t, Command.X_PLUS if k < 10 else Command.STOP)
            rec.log_status(t, JogStatus.OK if k < 20 else JogStatus.FENCE)
            rec.log_scalars(t, "plots/custom", [k, -k], names=["up", "down"])
        assert not path.exists()  # written as PATH.partial until close
        assert rec.partial_path == tmp_path / "session.rrd.partial"
        assert rec.partial_path.is_file()
    assert path.is_file()
    assert [p.name for p in tmp_path.iterdir()] == ["session.rrd"]

    (store,) = RrdReader(path).recordings()
    assert len(RrdReader(path).store()) > 0  # the file was finished: it has its footer/manifest
    assert store.recording_id == "test-run" and store.application_id == "glove-teleop"
    out = read_rrd(path)
    xpos, xquat = np.array(xpos), np.array(xquat)

    # moving bodies: one Transform3D row per tick, xyzw quaternions
    b1, b2, box = (model.body(name).id for name in ("link1", "link2", "box a"))
    for b, entity in ((b1, "world/link1"), (b2, "world/link2"), (box, r"world/box\ a")):
        cols = out[entity]
        assert np.allclose(cols["sim_time"], times, atol=1e-9)
        assert np.allclose(cols["Transform3D:translation"][:, 0], xpos[:, b], atol=1e-6)
        assert np.allclose(
            cols["Transform3D:quaternion"][:, 0], wxyz_to_xyzw(xquat[:, b]), atol=1e-6
        )
    # a body welded to the world is static
    assert "sim_time" not in out["world/table"]
    assert np.allclose(out["world/table"]["static:Transform3D:translation"], [[1, 0, 0.3]])

    # static geometry under world/<body>/<geom>, placed by the geom's local pose
    upper = out["world/link1/upper"]
    assert np.allclose(upper["static:Transform3D:translation"], [[0, 0, 0.1]])
    assert np.allclose(upper["static:Capsules3D:lengths"], [0.4])
    assert np.allclose(upper["static:Capsules3D:radii"], [0.05])
    assert np.allclose(
        upper["static:Capsules3D:translations"], [[0, 0, -0.2]]
    )  # centred like MuJoCo's
    assert upper["static:Capsules3D:colors"].tolist() == [_rgba32([1, 0, 0, 1])]
    drum = out["world/link2/drum"]
    assert np.allclose(drum["static:Cylinders3D:lengths"], [0.2]) and np.allclose(
        drum["static:Cylinders3D:radii"], [0.04]
    )
    assert np.allclose(drum["static:Cylinders3D:centers"], [[0, 0, 0]])
    ball = out["world/link2/ball"]
    assert np.allclose(ball["static:Ellipsoids3D:half_sizes"], [[0.03] * 3])
    assert np.allclose(ball["static:Transform3D:translation"], [[0, 0, 0.1]])
    assert ball["static:Ellipsoids3D:colors"].tolist() == [_rgba32([0, 0, 1, 0.5])]
    assert np.allclose(
        out["world/link2/egg"]["static:Ellipsoids3D:half_sizes"], [[0.01, 0.02, 0.03]]
    )
    top = out["world/table/top"]
    assert np.allclose(top["static:Boxes3D:half_sizes"], [[0.4, 0.3, 0.02]])
    assert np.allclose(
        out[r"world/box\ a/box\ a"]["static:Boxes3D:half_sizes"], [[0.05, 0.04, 0.03]]
    )
    floor = out["world/world/floor"]  # an infinite plane: a thin 10 m box whose top face is z = 0
    assert np.allclose(floor["static:Boxes3D:half_sizes"], [[5.0, 5.0, 0.0005]])
    assert np.allclose(floor["static:Boxes3D:centers"], [[0, 0, -0.0005]])
    assert "world/world/ghost" not in out  # alpha 0: not drawn
    assert out["world"]["static:ViewCoordinates:xyz"].shape == (1, 3)

    # TCP: transform + position plot
    assert np.allclose(out["world/tcp"]["Transform3D:translation"][:, 0], tcp_pos, atol=1e-6)
    assert np.allclose(
        out["world/tcp"]["Transform3D:quaternion"][:, 0],
        wxyz_to_xyzw(np.array(tcp_quat)),
        atol=1e-6,
    )
    assert np.allclose(out["world/tcp"]["static:TransformAxes3D:axis_length"], [0.08])
    assert np.allclose(out["plots/tcp_pos_m"]["Scalars:scalars"], tcp_pos)
    assert out["plots/tcp_pos_m"]["static:SeriesLines:names"] == ["x", "y", "z"]

    # glove: both time lines
    g = out["glove/angles_deg"]
    assert g["sample"].tolist() == list(range(100, 100 + n))
    assert g["sample"].dtype == np.int64
    assert np.allclose(g["sim_time"], times, atol=1e-9)
    assert np.allclose(g["Scalars:scalars"], np.linspace(0, 21, 22) + np.arange(n)[:, None])
    assert g["static:SeriesLines:names"] == list(CHANNEL_NAMES)
    assert out["glove/button"]["Scalars:scalars"][:, 0].tolist() == [
        1.0 if k % 3 == 0 else 0.0 for k in range(n)
    ]

    # spotter
    s = out["spotting/net1"]
    assert np.allclose(s["Scalars:scalars"][:, 0], np.arange(n) / n)
    assert s["static:SeriesLines:names"] == ["G1", "G2", "G3"]
    s2 = out["spotting/net2"]  # only the samples where net 2 ran
    assert np.allclose(s2["sim_time"], times[::2], atol=1e-9)
    assert np.allclose(s2["Scalars:scalars"][:, 1], 0.2 * np.arange(0, n, 2) / n)
    assert out["spotting/fresh"]["Scalars:scalars"][:, 0].tolist() == [
        1.0 if k == 5 else 0.0 for k in range(n)
    ]
    # text logs: changes only, at the sample of the change
    gesture = out["spotting/gesture"]
    assert [r[0] for r in gesture["TextLog:text"]] == ["", "G2"]
    assert np.allclose(gesture["sim_time"], times[[0, 5]], atol=1e-9)
    assert [r[0] for r in out["spotting/candidate"]["TextLog:text"]] == ["", "G2"]
    assert np.allclose(out["spotting/candidate"]["sim_time"], times[[0, 3]], atol=1e-9)

    # commands, status (with levels), custom scalars
    assert [r[0] for r in out["teleop/command"]["TextLog:text"]] == ["X+", "STOP"]
    assert np.allclose(out["teleop/command"]["sim_time"], times[[0, 10]], atol=1e-9)
    st = out["teleop/status"]
    assert [r[0] for r in st["TextLog:text"]] == ["OK", "FENCE"]
    assert [r[0] for r in st["TextLog:level"]] == ["INFO", "WARN"]
    assert np.allclose(st["sim_time"], times[[0, 20]], atol=1e-9)
    c = out["plots/custom"]
    assert c["Scalars:scalars"].tolist() == [[k, -k] for k in range(n)]
    assert c["static:SeriesLines:names"] == ["up", "down"]


def test_log_spot_takes_the_spotters_spot(tmp_path):
    path = tmp_path / "spot.rrd"
    with Recorder(path) as rec:
        rec.log_spot(0.0, Spot(t=0.0, gesture=None, fresh=False, candidate=None, net1=np.zeros(10)))
        rec.log_spot(
            0.015,
            Spot(
                t=0.015,
                gesture="G4",
                fresh=True,
                candidate="G4",
                net1=np.full(10, 0.3),
                net2=np.array([0.9]),
                rejected_by=None,
            ),
        )
    out = read_rrd(path)
    assert out["spotting/net1"]["Scalars:scalars"].shape == (2, 10)
    assert out["spotting/net2"]["Scalars:scalars"].tolist() == [[0.9]]
    assert [r[0] for r in out["spotting/gesture"]["TextLog:text"]] == ["", "G4"]
    assert out["spotting/candidate"]["TextLog:text"] == [[""], ["G4"]]


def test_two_recorders_do_not_mix(tmp_path):
    a, b = tmp_path / "a.rrd", tmp_path / "b.rrd"
    with Recorder(a) as ra, Recorder(b) as rb:
        for k in range(5):
            ra.log_scalars(k * 0.1, "only/a", [k])
            rb.log_scalars(k * 0.1, "only/b", [10 * k])
    out_a, out_b = read_rrd(a), read_rrd(b)
    assert "only/b" not in out_a and "only/a" not in out_b
    assert out_a["only/a"]["Scalars:scalars"][:, 0].tolist() == [0, 1, 2, 3, 4]
    assert out_b["only/b"]["Scalars:scalars"][:, 0].tolist() == [0, 10, 20, 30, 40]


def test_an_error_inside_the_block_leaves_no_file(tmp_path):
    path = tmp_path / "crash.rrd"
    with pytest.raises(RuntimeError, match="boom"):
        with Recorder(path) as rec:
            rec.log_scalars(0.0, "x", [1.0])
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_a_recorder_dropped_without_close_leaves_no_file(tmp_path):
    rec = Recorder(tmp_path / "dropped.rrd")
    rec.log_scalars(0.0, "x", [1.0])
    assert len(list(tmp_path.iterdir())) == 1  # the temporary file
    del rec
    gc.collect()
    assert list(tmp_path.iterdir()) == []


def test_no_path_records_nothing(tmp_path, cell):
    model, data = cell
    rec = Recorder(None)
    assert not rec.enabled
    rec.log_model(model)
    rec.log_bodies(0.0, model, data)
    rec.log_tcp(0.0, [0, 0, 0], [1, 0, 0, 0])
    rec.log_glove(0.0, 0, np.zeros(22), False)
    rec.log_command(0.0, Command.STOP)
    rec.log_status(0.0, JogStatus.OK)
    rec.log_scalars(0.0, "x", [1.0])
    rec.close()
    assert list(tmp_path.iterdir()) == []


def test_bad_arguments_are_named(tmp_path):
    with pytest.raises(RecorderError, match=r"folder .*nowhere does not exist"):
        Recorder(tmp_path / "nowhere" / "x.rrd")
    with pytest.raises(RecorderError, match=r"flush_rows must be an integer ≥ 1, got 0"):
        Recorder(tmp_path / "x.rrd", flush_rows=0)
    rec = Recorder(tmp_path / "x.rrd")
    try:
        with pytest.raises(
            RecorderError,
            match=r"log_glove sample 7: angles_deg: expected 22 values, got shape \(21,\)",
        ):
            rec.log_glove(0.1, 7, np.zeros(21), False)
        with pytest.raises(
            RecorderError, match=r"log_tcp: quat_wxyz: expected 4 values, got shape \(3,\)"
        ):
            rec.log_tcp(0.1, [0, 0, 0], [1, 0, 0])
        rec.log_scalars(0.0, "plots/v", [1.0, 2.0])
        with pytest.raises(
            RecorderError,
            match=r"'plots/v': logged as scalars of 2 value\(s\) before, now as scalars of 3",
        ):
            rec.log_scalars(0.1, "plots/v", [1.0, 2.0, 3.0])
        with pytest.raises(
            RecorderError, match=r"entity 'plots/w': 1 series name\(s\) for 2 value\(s\)"
        ):
            rec.log_scalars(0.1, "plots/w", [1.0, 2.0], names=["one"])
        with pytest.raises(RecorderError, match=r"time must be finite, got nan"):
            rec.log_scalars(float("nan"), "plots/v", [1.0, 2.0])
        with pytest.raises(RecorderError, match=r"log_command: expected a Command, got 'X\+'"):
            rec.log_command(0.0, "X+")
        with pytest.raises(RecorderError, match=r"log_status: expected a JogStatus, got 'OK'"):
            rec.log_status(0.0, "OK")
    finally:
        rec.close()


def test_read_rrd_errors_name_the_file(tmp_path):
    with pytest.raises(RecorderError, match=r"missing.rrd: no such file"):
        read_rrd(tmp_path / "missing.rrd")
    junk = tmp_path / "junk.rrd"
    junk.write_bytes(b"not a recording at all")
    with pytest.raises(RecorderError, match=r"junk.rrd: cannot read it as a Rerun .rrd file"):
        read_rrd(junk)


def test_ten_thousand_ticks_are_all_recorded(tmp_path):
    """The cost figure of the report: tcp + 10 moving bodies + a command per tick, 10 000 ticks."""
    chain = (
        "".join(
            f'<body name="b{k}" pos="0 0 0.1"><joint type="hinge" axis="0 0 1"/>'
            f'<geom type="capsule" size="0.02 0.05"/>'
            for k in range(10)
        )
        + "</body>" * 10
    )
    model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{chain}</worldbody></mujoco>")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    path = tmp_path / "bench.rrd"
    with Recorder(path) as rec:
        rec.log_model(model)
        start = time.perf_counter()
        for k in range(10_000):
            t = k * 0.01
            rec.log_bodies(t, model, data)
            rec.log_tcp(t, data.xpos[10], data.xquat[10])
            rec.log_command(t, Command.X_PLUS if k % 2 else Command.STOP)  # a change each tick
        logging_s = time.perf_counter() - start
    total_s = time.perf_counter() - start
    print(
        f"\n10 000 ticks: logging {logging_s * 1e3:.0f} ms ({logging_s * 1e2:.1f} µs/tick), "
        f"with close {total_s * 1e3:.0f} ms, file {path.stat().st_size / 1e6:.2f} MB"
    )
    out = read_rrd(path)
    assert all(
        out[f"world/b{k}"]["Transform3D:translation"].shape == (10_000, 1, 3) for k in range(10)
    )
    assert len(out["teleop/command"]["TextLog:text"]) == 10_000
    # its cost is printed (pytest -s) and measured by the bench (recorder case), never asserted here
