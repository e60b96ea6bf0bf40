"""Command enum and the paper's Table I command map."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleop.commands.command import Command
from teleop.commands.command_map import COMMAND_MAP_FORMAT, CommandMap
from teleop.errors import CommandError, TeleopError
from tests.support.hostile_json import HOSTILE_JSON

TRANSLATIONS = ["X+", "X-", "Y+", "Y-", "Z+", "Z-"]
ROTATIONS = ["RX+", "RX-", "RY+", "RY-", "RZ+", "RZ-"]


def test_command_has_eighteen_table_commands_plus_none():
    assert len(Command) == 19
    assert Command.NONE in Command
    assert len(set(Command) - {Command.NONE}) == 18


def test_labels_are_the_short_names():
    assert Command.X_PLUS.label == "X+"
    assert Command.RZ_MINUS.label == "RZ-"
    assert Command.STOP.label == "STOP"
    assert Command.VACUUM_ON.label == "VACUUM_ON"
    assert len({c.label for c in Command}) == len(Command)


@pytest.mark.parametrize("command", list(Command))
def test_parse_accepts_label_and_name_in_any_case(command):
    for text in (
        command.label,
        command.name,
        command.label.lower(),
        command.name.lower(),
        f"  {command.label} ",
    ):
        assert Command.parse(text) is command


def test_parse_accepts_unicode_minus_as_in_the_paper():
    assert Command.parse("X\u2212") is Command.X_MINUS
    assert Command.parse("rz\u2212") is Command.RZ_MINUS


def test_parse_unknown_lists_valid_names():
    with pytest.raises(
        CommandError, match=r"unknown command 'W\+'; expected one of: NONE, STOP, X\+, X-"
    ) as ei:
        Command.parse("W+")
    assert "VACUUM_OFF" in str(ei.value)
    assert isinstance(ei.value, TeleopError)


def test_parse_rejects_non_strings():
    with pytest.raises(CommandError, match="expected a command name"):
        Command.parse(3)


def test_kinds_partition_the_commands():
    trans = {c for c in Command if c.is_translation}
    rot = {c for c in Command if c.is_rotation}
    shots = {c for c in Command if c.is_one_shot}
    assert {c.label for c in trans} == set(TRANSLATIONS)
    assert {c.label for c in rot} == set(ROTATIONS)
    assert shots == {Command.SAVE_POSE, Command.VACUUM_ON, Command.VACUUM_OFF}
    assert {c for c in Command if c.is_jog} == trans | rot
    rest = set(Command) - trans - rot - shots
    assert rest == {Command.NONE, Command.STOP, Command.RETURN_TO_POSE, Command.LOOP}


@pytest.mark.parametrize(
    "label,axis,sign",
    [
        ("X+", 0, 1),
        ("X-", 0, -1),
        ("Y+", 1, 1),
        ("Y-", 1, -1),
        ("Z+", 2, 1),
        ("Z-", 2, -1),
        ("RX+", 0, 1),
        ("RX-", 0, -1),
        ("RY+", 1, 1),
        ("RY-", 1, -1),
        ("RZ+", 2, 1),
        ("RZ-", 2, -1),
    ],
)
def test_jog_axis_and_sign(label, axis, sign):
    c = Command.parse(label)
    assert (c.axis, c.sign) == (axis, sign)


def test_non_jogs_have_no_axis_or_sign():
    for c in Command:
        if not c.is_jog:
            assert c.axis is None and c.sign is None


# -- Table I ---------------------------------------------------------------------------------------


def test_paper_table_is_table_one_exactly():
    m = CommandMap.paper()
    expected = {
        ("G1", True): "STOP",
        ("G1", False): "STOP",
        ("G8", True): "SAVE_POSE",
        ("G8", False): "SAVE_POSE",
        ("G9", True): "RETURN_TO_POSE",
        ("G9", False): "LOOP",
        ("G10", True): "VACUUM_ON",
        ("G10", False): "VACUUM_OFF",
    }
    for k in range(6):
        expected[(f"G{k + 2}", True)] = TRANSLATIONS[k]
        expected[(f"G{k + 2}", False)] = ROTATIONS[k]
    assert {key: c.label for key, c in m.items()} == expected
    assert len(m) == 20
    assert m.gestures == tuple(f"G{i}" for i in range(1, 11))
    assert m.commands() == set(Command) - {Command.NONE}
    assert len(m.commands()) == 18
    assert m.name == "paper-table-1"


def test_lookup_button_selects_translation_or_rotation():
    m = CommandMap.paper()
    assert m.lookup("G2", True) is Command.X_PLUS
    assert m.lookup("G2", False) is Command.RX_PLUS
    assert m.lookup("G7", True) is Command.Z_MINUS
    assert m.lookup("G7", False) is Command.RZ_MINUS


def test_lookup_none_is_none_command():
    m = CommandMap.paper()
    assert m.lookup(None, True) is Command.NONE
    assert m.lookup(None, False) is Command.NONE


def test_lookup_unknown_gesture_names_it_and_the_known_ones():
    with pytest.raises(
        CommandError,
        match=r"gesture 'G11' is not in command map 'paper-table-1'; known gestures: G1, G2,",
    ):
        CommandMap.paper().lookup("G11", True)


def test_check_gestures_names_the_missing():
    m = CommandMap.paper()
    m.check_gestures(["G1", "G10", None])
    with pytest.raises(CommandError, match=r"no entry for gesture\(s\) 'G12', 'fist'"):
        m.check_gestures(["G1", "G12", "fist"])


def test_one_button_state_only_is_rejected():
    with pytest.raises(CommandError, match="gesture 'G1' has no command for button off"):
        CommandMap({("G1", True): Command.STOP})


def test_bad_cells_are_rejected():
    with pytest.raises(CommandError, match="button must be True or False"):
        CommandMap({("G1", 1): Command.STOP})
    with pytest.raises(CommandError, match="gesture must be a non-empty name"):
        CommandMap({("", True): Command.STOP, ("", False): Command.STOP})
    with pytest.raises(CommandError, match="expected a Command, got 'STOP'"):
        CommandMap({("G1", True): "STOP", ("G1", False): "STOP"})
    with pytest.raises(CommandError, match="command map is empty"):
        CommandMap({})


def test_json_round_trip(tmp_path):
    m = CommandMap.paper()
    path = tmp_path / "map.json"
    m.to_json(path)
    data = json.loads(path.read_text())
    assert data["format"] == COMMAND_MAP_FORMAT and data["version"] == 1
    assert data["gestures"]["G1"] == "STOP"
    assert data["gestures"]["G2"] == {"on": "X+", "off": "RX+"}
    back = CommandMap.from_json(path)
    assert back == m
    assert back.name == "paper-table-1"
    assert list(tmp_path.iterdir()) == [path]  # no temp file left behind


@given(
    st.dictionaries(
        st.text(st.characters(codec="utf-8", exclude_categories=["Cs"]), min_size=1).filter(
            str.strip
        ),
        st.tuples(st.sampled_from(list(Command)), st.sampled_from(list(Command))),
        min_size=1,
        max_size=30,
    )
)
def test_any_table_round_trips_through_json(cells):
    table = {}
    for g, (on, off) in cells.items():
        table[(g, True)] = on
        table[(g, False)] = off
    m = CommandMap(table, name="t")
    text = json.dumps(m.to_dict())
    back = CommandMap.from_dict(json.loads(text))
    assert back == m
    for (g, b), c in m.items():
        assert back.lookup(g, b) is c


def test_a_thirty_gesture_table_loads(tmp_path):
    gestures = {f"G{i}": ("NONE" if i > 10 else {"on": "X+", "off": "RX-"}) for i in range(1, 31)}
    path = tmp_path / "g30.json"
    path.write_text(
        json.dumps(
            {"format": COMMAND_MAP_FORMAT, "version": 1, "name": "g30", "gestures": gestures}
        )
    )
    m = CommandMap.from_json(path)
    assert len(m.gestures) == 30 and m.gestures[-1] == "G30"
    assert m.lookup("G30", True) is Command.NONE
    assert m.lookup("G3", False) is Command.RX_MINUS


def _write(tmp_path, obj, raw=None):
    path = tmp_path / "bad.json"
    path.write_text(raw if raw is not None else json.dumps(obj))
    return path


def _doc(**kw):
    d = {"format": COMMAND_MAP_FORMAT, "version": 1, "gestures": {"G1": "STOP"}}
    d.update(kw)
    return d


@pytest.mark.parametrize(
    "doc,message",
    [
        (_doc(format="other"), r"field 'format' is 'other', expected 'glove-teleop-command-map'"),
        (_doc(version=2), r"field 'version' is 2, expected 1"),
        (_doc(version=True), r"field 'version' is True, expected 1"),
        (_doc(version=1.0), r"field 'version' is 1\.0, expected 1"),
        (_doc(extra=1), r"unknown field\(s\) extra"),
        (_doc(name=3), r"field 'name' must be a string"),
        (_doc(gestures={}), r"field 'gestures' must be a non-empty object"),
        (_doc(gestures={"G1": "JUMP"}), r"gesture 'G1': unknown command 'JUMP'; expected one of"),
        (
            _doc(gestures={"G2": {"on": "X+"}}),
            r"gesture 'G2': expected keys 'on' and 'off', got 'on'",
        ),
        (
            _doc(gestures={"G2": {"on": "X+", "off": "RX+", "up": "Z+"}}),
            r"gesture 'G2': expected keys",
        ),
        (_doc(gestures={"G3": 5}), r"gesture 'G3': expected a command name or"),
        ([1, 2], r"expected a JSON object, got list"),
    ],
)
def test_bad_json_tables_name_the_file_and_field(tmp_path, doc, message):
    path = _write(tmp_path, doc)
    with pytest.raises(CommandError, match=message) as ei:
        CommandMap.from_json(path)
    assert str(path) in str(ei.value)


def test_duplicate_gesture_in_json_is_rejected(tmp_path):
    raw = (
        '{"format": "glove-teleop-command-map", "version": 1, '
        '"gestures": {"G1": "STOP", "G1": "X+"}}'
    )
    with pytest.raises(CommandError, match=r"bad.json: key 'G1' appears twice"):
        CommandMap.from_json(_write(tmp_path, None, raw))


def test_not_json_and_missing_file(tmp_path):
    with pytest.raises(CommandError, match=r"not valid JSON \(line 1, column"):
        CommandMap.from_json(_write(tmp_path, None, "{nope"))
    with pytest.raises(CommandError, match=r"missing.json: cannot read"):
        CommandMap.from_json(tmp_path / "missing.json")


def test_a_map_that_is_not_utf8_or_nested_too_deeply_is_one_line_naming_the_file(tmp_path):
    latin1 = tmp_path / "latin1.json"
    latin1.write_bytes(b'{"format": "glove-teleop-command-map", "name": "\xe9"}')
    with pytest.raises(CommandError) as ei:
        CommandMap.from_json(latin1)
    assert str(ei.value) == (
        f"command map {latin1}: not UTF-8 text (byte 48: invalid continuation byte)"
    )
    deep = _write(tmp_path, None, "[" * 100_000 + "]" * 100_000)
    with pytest.raises(CommandError) as ei:
        CommandMap.from_json(deep)
    assert str(ei.value) == f"command map {deep}: JSON nested too deeply"


def test_byte_flipped_command_maps_load_or_are_one_command_error(tmp_path):
    from tests.support.glove_fixtures import assert_flips_are_refused

    good = tmp_path / "good.json"
    CommandMap.paper().to_json(good)
    path = tmp_path / "m.json"
    refused = assert_flips_are_refused(
        good.read_bytes(),
        CommandMap.from_json,
        CommandError,
        path,
        n=300,
        seed=7,
        where=f"command map {path}",
    )
    assert refused > 200


_HOSTILE_JSON = st.sampled_from([*HOSTILE_JSON, '{"on": "X+"}', '{"on": 1, "off": []}'])


@settings(max_examples=80, deadline=None)
@given(
    key=st.sampled_from(["G1", "G2", "\\ud800", "G\\u001b[2J", "", "name"]),
    value=_HOSTILE_JSON,
)
def test_fuzzed_command_map_loads_or_is_one_command_error(tmp_path_factory, key, value):
    path = tmp_path_factory.mktemp("map") / "m.json"
    doc = json.loads(json.dumps(CommandMap.paper().to_dict()))
    doc["@@K@@"] = "@@V@@"
    text = json.dumps(doc).replace('"@@K@@"', json.dumps(key).replace("\\\\", "\\"))
    path.write_text(text.replace('"@@V@@"', value), encoding="utf-8")
    try:
        CommandMap.from_json(path)
    except CommandError as exc:
        assert str(exc).startswith(f"command map {path}") and "\n" not in str(exc)
