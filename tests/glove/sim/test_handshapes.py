"""The hand-shape library: 30 distinct, plausible, named shapes; G7 on the way from G5 to G6."""

import json
from importlib import resources

import numpy as np
import pytest

from glove.errors import GloveValueError
from glove.layout import CHANNEL_NAMES, RANGE_HI_DEG, RANGE_LO_DEG, channel_index
from glove.sim.handshapes import (
    PAPER_GESTURES,
    TEST4_GESTURES,
    HandShape,
    load_library,
    nearest_shapes,
    pairwise_distances_deg,
    parse_library,
    rest_pose,
    shape,
)
from glove.sim.motion import FINGER_GROUPS


def _doc():
    return json.loads(resources.files("glove.sim").joinpath("data/handshapes.json").read_text())


def test_library_has_thirty_named_described_shapes_in_order():
    lib = load_library()
    assert [s.name for s in lib] == list(TEST4_GESTURES) == [f"G{i}" for i in range(1, 31)]
    assert PAPER_GESTURES == TEST4_GESTURES[:10]
    descriptions = [s.description for s in lib]
    assert all(len(d) > 10 for d in descriptions)
    assert len(set(descriptions)) == 30


def test_every_shape_is_inside_the_joint_ranges_with_a_margin_on_flexion():
    m = np.stack([s.angles_deg for s in load_library()] + [rest_pose().angles_deg])
    assert np.all(m >= RANGE_LO_DEG) and np.all(m <= RANGE_HI_DEG)
    # a straight finger is not hyper-extended to the sensor's limit: noise would saturate the raw
    # byte
    pip = [channel_index(f"{f}_pip") for f in ("index", "middle", "ring", "little")]
    assert np.all(m[:, pip] >= RANGE_LO_DEG[pip] + 5)


def test_angles_are_read_only():
    with pytest.raises(ValueError):
        load_library()[0].angles_deg[0] = 1.0


def test_pairwise_distances_separate_all_shapes_and_the_paper_gestures_more():
    d = pairwise_distances_deg()
    iu = np.triu_indices(30, 1)
    assert d[iu].min() >= 40.0  # well above the ~20 deg norm of a user's offsets over 22 channels
    assert np.median(d[iu]) > 120.0
    d10 = d[:10, :10][np.triu_indices(10, 1)]
    assert d10.min() >= 50.0


def _mix(a: str, b: str, groups_from_b: set[str]) -> np.ndarray:
    """Posture whose finger groups in ``groups_from_b`` are at shape b and the others at shape a."""
    out = shape(a).angles_deg.copy()
    for name, chans in FINGER_GROUPS:
        if name in groups_from_b:
            out[list(chans)] = shape(b).angles_deg[list(chans)]
    return out


def test_g7_lies_between_g5_and_g6_when_middle_ring_and_little_close_first():
    p = _mix("G5", "G6", {"middle", "ring", "little", "palm_wrist"})
    names, dist = nearest_shapes(p)
    d = pairwise_distances_deg()
    assert names == "G7"
    assert dist < 0.2 * d[4, 6]  # much nearer G7 than G7 is to G5
    assert d[4, 6] > 120 and d[5, 6] > 120  # and G7 itself is far from both ends


def test_the_straight_line_from_g5_to_g6_does_not_pass_g7():
    a, b = shape("G5").angles_deg, shape("G6").angles_deg
    names, _ = nearest_shapes(a + np.linspace(0, 1, 101)[:, None] * (b - a))
    assert "G7" not in set(names.tolist())  # it takes fingers moving at different times


def test_nearest_shapes_of_library_shapes_are_themselves():
    m = np.stack([s.angles_deg for s in load_library()])
    names, dist = nearest_shapes(m)
    assert names.tolist() == list(TEST4_GESTURES)
    assert np.all(dist == 0)


def test_rest_pose_is_not_a_library_gesture_and_not_near_one():
    names, dist = nearest_shapes(rest_pose().angles_deg)
    assert dist > 40.0
    assert shape("rest") is rest_pose()


def test_unknown_shape_name_lists_valid_names():
    with pytest.raises(KeyError, match=r"unknown hand shape 'G31'; valid names: G1..G30"):
        shape("G31")


def test_parse_library_names_missing_channel():
    doc = _doc()
    del doc["shapes"][3]["angles_deg"]["ring_pip"]
    with pytest.raises(
        GloveValueError,
        match=r"shapes\[3\]: angles_deg must name each of the 22 channels once; "
        r"missing \['ring_pip'\]",
    ):
        parse_library(doc, "lib.json")


def test_parse_library_names_out_of_range_angle():
    doc = _doc()
    doc["shapes"][0]["angles_deg"]["index_pip"] = 150.0
    with pytest.raises(
        GloveValueError, match=r"'G1': index_pip = 150.0 deg is outside the joint range \[0, 110\]"
    ):
        parse_library(doc, "lib.json")


def test_parse_library_rejects_duplicates_and_wrong_format():
    doc = _doc()
    doc["shapes"][1]["name"] = "G1"
    with pytest.raises(GloveValueError, match=r"duplicate shape names \['G1'\]"):
        parse_library(doc, "lib.json")
    with pytest.raises(
        GloveValueError, match="expected a JSON object with format 'glove-teleop-handshapes'"
    ):
        parse_library({"format": "x"}, "lib.json")
    doc = _doc()
    doc["version"] = 9
    with pytest.raises(GloveValueError, match="unknown version 9, expected 1"):
        parse_library(doc, "lib.json")


def test_handshape_checks_length():
    with pytest.raises(GloveValueError, match="expected 22 angles, got shape \\(21,\\)"):
        HandShape("X", "x", np.zeros(21))


def test_json_keys_are_the_layout_channels():
    for s in _doc()["shapes"]:
        assert list(s["angles_deg"]) == list(CHANNEL_NAMES)
