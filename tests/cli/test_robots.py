"""``--robot``: the built-in arms, and a robot from a spec and MJCF files outside the package."""

from __future__ import annotations

import json
import shutil

import pytest

from teleop.cli.main import main
from teleop.sim.robot import RobotSpec, RobotSpecError, load_robot, models_dir, robot_names

_RENAMED = {  # a "new" arm: the UR5e-like files with every name the spec gives changed
    "shoulder_pan": "myarm_q1",
    "shoulder_lift": "myarm_q2",
    '"elbow"': '"myarm_q3"',
    "wrist_1": "myarm_q4",
    "wrist_2": "myarm_q5",
    "wrist_3": "myarm_q6",
    "ur5e_a": "myarm_servo",
    "ur5e_max_joint_speed": "myarm_speeds",
    '"tcp"': '"myarm_tcp"',
}


def _rename(name: str) -> str:
    for a, b in _RENAMED.items():
        name = name.replace(a.strip('"'), b.strip('"'))
    return name


def _outside_robot(folder):
    """models/ur5e*.xml copied to ``folder`` with new names, and a spec for them."""
    src = models_dir()
    for name in ("ur5e.xml", "ur5e_scene.xml", "ur5e_cell.xml"):
        text = (src / name).read_text()
        for a, b in _RENAMED.items():
            text = text.replace(a, b).replace(a.replace('"', "'"), b.replace('"', "'"))
        text = text.replace('joint="elbow"', 'joint="myarm_q3"').replace("ur5e.xml", "myarm.xml")
        (folder / name.replace("ur5e", "myarm")).write_text(text)
    shutil.copy(src / "environment.xml", folder / "environment.xml")
    spec = json.loads((src / "ur5e.json").read_text())
    spec["moving_geoms"] = [_rename(g) for g in spec["moving_geoms"]]
    spec.update(
        name="myarm",
        cell_mjcf="myarm_cell.xml",
        arm_mjcf="myarm_scene.xml",
        joints=[f"myarm_q{i}" for i in range(1, 7)],
        actuators=[f"myarm_servo{i}" for i in range(1, 7)],
        tcp_site="myarm_tcp",
        speed_numeric="myarm_speeds",
    )
    path = folder / "myarm.json"
    path.write_text(json.dumps(spec))
    return path


def test_the_built_in_robots_are_listed_the_default_first():
    assert robot_names() == ("irb140", "panda", "ur5e")
    assert [load_robot(n).n_joints for n in robot_names()] == [6, 7, 6]
    assert load_robot("panda").redundant and load_robot("panda").posture_cost > 0


def test_a_robot_outside_the_package_runs_jog_with_no_code(tmp_path, capsys):
    spec = _outside_robot(tmp_path)
    out = tmp_path / "jog.json"
    argv = ["jog", "--robot", str(spec), "--commands", "Z- 1.0; STOP 0.5", "--quiet"]
    assert main([*argv, "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["summary"]["robot"] == "myarm"
    z = [s["tcp_pos"][2] for s in doc["samples"]]
    assert z[0] - z[-1] == pytest.approx(0.10, abs=0.01)  # 1 s of Z- at 0.10 m/s
    assert "myarm_tcp" not in capsys.readouterr().err


def test_a_robot_outside_the_package_does_the_demo_task(tmp_path, capsys):
    spec = _outside_robot(tmp_path)
    out = tmp_path / "out"
    argv = ["demo", "--robot", str(spec), "--task", "pick-place", "--out", str(out), "--quiet"]
    assert main(argv) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert doc["robot"] == "myarm" and doc["task_success"] and doc["false_commands"] == 0


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({"joints": ["a", "b"]}, r"field 'actuators': expected one per joint \(2\), got 6"),
        ({"jog": {"speed": 1}}, r"field 'jog': unknown key 'speed'"),
        ({"cell_mjcf": 5}, r"field 'cell_mjcf': expected a non-empty printable string"),
        ({"colour": "red"}, r"unknown field 'colour'"),
        ({"posture_cost": float("nan")}, r"field 'posture_cost': expected a number"),
    ],
)
def test_a_bad_spec_is_named_field_by_field(tmp_path, edit, message):
    spec = json.loads((models_dir() / "ur5e.json").read_text())
    spec.update(edit)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(spec))
    with pytest.raises(RobotSpecError, match=message) as e:
        RobotSpec.from_file(path)
    assert str(path) in str(e.value)


def test_an_unknown_robot_or_a_broken_spec_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["jog", "--robot", "kuka", "--commands", "X+ 0.1"])
    assert e.value.code == 2
    assert "unknown robot 'kuka'; expected one of irb140, panda, ur5e" in capsys.readouterr().err
    bad = tmp_path / "r.json"
    bad.write_bytes(b"\xff{")
    with pytest.raises(SystemExit) as e:
        main(["demo", "--robot", str(bad), "--out", str(tmp_path / "o")])
    assert e.value.code == 2 and "not valid UTF-8 JSON" in capsys.readouterr().err
    # a spec whose MJCF is missing: a one-line error naming the file, exit 2
    spec = json.loads((models_dir() / "ur5e.json").read_text())
    spec["cell_mjcf"] = "nowhere.xml"
    (tmp_path / "m.json").write_text(json.dumps(spec))
    rc = main(["jog", "--robot", str(tmp_path / "m.json"), "--commands", "X+ 0.1", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and "nowhere.xml" in err and "Traceback" not in err


def test_the_redundant_arm_gets_a_posture_task_and_the_reference_ik():
    from teleop.build import build_cell
    from teleop.control.fast_ik import IKBackend

    _, jog = build_cell("panda")
    assert jog.n_joints == 7 and jog.posture_task is not None
    assert jog.ik_backend is IKBackend.MINK and jog.fast_ik is None
    _, jog = build_cell("ur5e")
    assert jog.n_joints == 6 and jog.posture_task is None and jog.ik_backend is IKBackend.FAST


def test_byte_flipped_robot_specs_load_or_are_one_robot_spec_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    for p in models_dir().iterdir():  # the spec's MJCF files, beside it
        if p.suffix == ".xml":
            shutil.copy(p, tmp_path / p.name)
    good = (models_dir() / "ur5e.json").read_bytes()
    path = tmp_path / "spec.json"
    refused = assert_flips_are_refused(
        good, RobotSpec.from_file, RobotSpecError, path, n=200, seed=3, where=f"robot spec {path}"
    )
    assert refused > 100
