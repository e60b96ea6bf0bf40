"""The hand-shape library: the shipped 30 distinct, plausible, named shapes (G7 on the way from G5
to G6), and libraries of any size and names read from a user's file."""

import json
from importlib import resources

import numpy as np
import pytest

from glove.errors import GloveValueError
from glove.layout import CHANNEL_NAMES, RANGE_HI_DEG, RANGE_LO_DEG, channel_index
from glove.sim.handshapes import (
    HandShape,
    HandShapeLibrary,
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
    assert [s.name for s in lib] == list(lib.names) == [f"G{i}" for i in range(1, 31)]
    assert lib.is_shipped and lib.name == "shipped" and lib.describe_names() == "G1..G30"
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
    assert names.tolist() == list(load_library().names)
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


def _small_doc(*names: str) -> dict:
    """A library document of shapes of the shipped file renamed ``names`` (G5, G6, ... in order)."""
    doc = _doc()
    picks = [doc["shapes"][k] for k in (4, 5, 1, 11, 7, 13)[: len(names)]]
    return {
        **doc,
        "name": "mine",
        "shapes": [{**s, "name": n} for s, n in zip(picks, names, strict=True)],
    }


def test_a_users_library_of_any_size_and_names_loads_from_its_file(tmp_path):
    f = tmp_path / "six.json"
    f.write_text(json.dumps(_small_doc("open", "fist", "point", "shaka", "ok", "bend")))
    lib = load_library(f)
    assert isinstance(lib, HandShapeLibrary) and len(lib) == 6 and lib.name == "mine"
    assert lib.names == ("open", "fist", "point", "shaka", "ok", "bend")
    assert lib.index_of("shaka") == 3 and "fist" in lib and "G1" not in lib and "rest" not in lib
    assert np.array_equal(lib.shape("open").angles_deg, shape("G5").angles_deg)
    assert lib.shape("rest").angles_deg.tolist() == rest_pose().angles_deg.tolist()
    assert not lib.is_shipped and lib.digest != load_library().digest
    assert lib.source == str(f) and lib.describe()["gestures"] == list(lib.names)
    assert pairwise_distances_deg(lib).shape == (6, 6)
    with pytest.raises(
        GloveValueError,
        match=r"unknown gesture\(s\) \['G1'\] for hand-shape "
        r"library 'mine'; expected one of open, fist, point, shaka, ok, bend",
    ):
        lib.check_names(["open", "G1", None])
    with pytest.raises(KeyError, match="unknown hand shape 'G2'; valid names: open, fist"):
        lib.shape("G2")
    # the same shapes under the same names are the same hands: the digest ignores descriptions
    doc = _small_doc("open", "fist", "point", "shaka", "ok", "bend")
    doc["shapes"][0]["description"] = "something else"
    assert load_library(HandShapeLibrary(*parse_library(doc))).digest == lib.digest


def test_the_shipped_library_read_from_a_copy_of_its_file_is_the_shipped_one(tmp_path):
    f = tmp_path / "copy.json"
    f.write_text(json.dumps(_doc()))
    assert load_library(f).is_shipped and load_library(f).name == "copy"


@pytest.mark.parametrize(
    ("names", "match"),
    [
        (("open",), "'shapes' must be a list of at least 2 shapes"),
        (("open", "rest"), "shape name 'rest' is reserved for the rest pose"),
        (("open", "Rest"), "shape name 'Rest' is reserved for the rest pose"),
        (("open", ""), "shape name '' is not a name of 1-32 letters, digits"),
        (("open", "thumb up"), "shape name 'thumb up' is not a name"),
        (("open", "a;b"), "shape name 'a;b' is not a name"),
        (("open", "-x"), "shape name '-x' is not a name"),
        (("open", "é"), "shape name 'é' is not a name"),
        (("open", "x" * 33), "is not a name of 1-32"),
        (("open", "fist", "open"), r"duplicate shape names \['open'\]"),
    ],
)
def test_a_bad_library_is_refused_naming_the_file_and_field(tmp_path, names, match):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(_small_doc(*names)))
    with pytest.raises(GloveValueError, match=match) as err:
        load_library(f)
    assert str(f) in str(err.value)


def test_a_library_file_that_is_not_json_or_missing_says_so(tmp_path):
    with pytest.raises(GloveValueError, match="cannot read"):
        load_library(tmp_path / "none.json")
    f = tmp_path / "x.json"
    f.write_text("{")
    with pytest.raises(GloveValueError, match=f"hand-shape library {f}: not valid JSON"):
        load_library(f)
    f.write_text('{"format": "glove-teleop-handshapes", "version": true}')
    with pytest.raises(GloveValueError, match="unknown version True"):
        load_library(f)


def test_a_shape_name_must_be_a_string(tmp_path):
    doc = _small_doc("open", "fist")
    doc["shapes"][1]["name"] = 7
    with pytest.raises(GloveValueError, match="shape name 7 is not a name"):
        parse_library(doc, "lib.json")


def test_byte_flipped_libraries_load_or_are_one_glove_value_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    good = resources.files("glove.sim").joinpath("data/handshapes.json").read_bytes()
    path = tmp_path / "lib.json"
    refused = assert_flips_are_refused(good, load_library, GloveValueError, path, n=200, seed=9)
    assert refused > 20
