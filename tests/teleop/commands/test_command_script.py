"""Command-script parsing: round trip (hypothesis) and error messages naming the entry."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from teleop.commands.command import Command
from teleop.commands.script import (
    ScriptEntry,
    format_command_script,
    parse_command_script,
    script_duration_s,
)
from teleop.errors import CommandError


def test_parses_the_documented_example():
    entries = parse_command_script("X+ 1.0; STOP 0.5; VACUUM_ON 0.2")
    assert entries == [
        ScriptEntry(Command.X_PLUS, 1.0),
        ScriptEntry(Command.STOP, 0.5),
        ScriptEntry(Command.VACUUM_ON, 0.2),
    ]
    assert script_duration_s(entries) == pytest.approx(1.7)


def test_newlines_case_suffix_and_blank_entries():
    text = "\n  rz- 2s ;\n\nsave_pose 0\nx_minus .25 ;"
    assert parse_command_script(text) == [
        ScriptEntry(Command.RZ_MINUS, 2.0),
        ScriptEntry(Command.SAVE_POSE, 0.0),
        ScriptEntry(Command.X_MINUS, 0.25),
    ]


def test_duration_is_always_a_float():
    (e,) = parse_command_script("Y+ 3")
    assert type(e.duration_s) is float and e.duration_s == 3.0


entries_st = st.lists(
    st.builds(
        ScriptEntry,
        st.sampled_from(list(Command)),
        st.floats(min_value=1e-9, max_value=1e6, allow_nan=False, allow_infinity=False),
    ),
    min_size=1,
    max_size=20,
)


@given(entries_st)
def test_parse_format_round_trip(entries):
    text = format_command_script(entries)
    assert parse_command_script(text) == entries


@given(entries_st, st.sampled_from(["; ", ";", "\n", " ;\n "]))
def test_any_separator_gives_the_same_entries(entries, sep):
    text = sep.join(f"{e.command.name.lower()} {e.duration_s!r}s" for e in entries)
    assert parse_command_script(text) == entries


@given(st.text(max_size=40))
def test_arbitrary_text_parses_or_raises_command_error(text):
    try:
        entries = parse_command_script(text)
    except CommandError:
        return
    assert entries and all(math.isfinite(e.duration_s) for e in entries)


bad_entries = st.sampled_from(
    [
        "JUMP 1",
        "X+",
        "X+ 1 2",
        "X+ abc",
        "X+ -1",
        "X+ nan",
        "STOP 0",
        "Z- 1e999",
        "1.0 X+",
        "X+ 1ms",
    ]
)


@given(entries_st, bad_entries, st.integers(0, 20))
def test_a_bad_entry_anywhere_is_named_by_position_and_text(entries, bad, k):
    k = min(k, len(entries))
    texts = [f"{e.command.label} {e.duration_s!r}" for e in entries]
    texts.insert(k, bad)
    with pytest.raises(CommandError) as ei:
        parse_command_script("; ".join(texts))
    assert str(ei.value).startswith(f"command script entry {k + 1} ({bad!r}): ")


@pytest.mark.parametrize(
    "text,message",
    [
        (
            "X+ 1; JUMP 2",
            r"entry 2 \('JUMP 2'\): unknown command 'JUMP'; expected one of: NONE, STOP",
        ),
        (
            "X+ 1; Y+",
            r"entry 2 \('Y\+'\): expected 'COMMAND SECONDS', e\.g\. 'X\+ 1\.0', got 1 word",
        ),
        ("X+ 1 2", r"entry 1 \('X\+ 1 2'\): expected 'COMMAND SECONDS'.*got 3 word"),
        ("STOP 0.5; X+ abc", r"entry 2 \('X\+ abc'\): duration 'abc' is not a number of seconds"),
        ("X+ -1", r"entry 1 \('X\+ -1'\): duration '-1' is not a number"),
        ("X+ nan", r"entry 1 \('X\+ nan'\): duration 'nan' is not a number"),
        ("X+ inf", r"entry 1 \('X\+ inf'\): duration 'inf' is not a number"),
        ("X+ 1_000", r"duration '1_000' is not a number"),
        (
            "X+ 1e999",
            r"entry 1 \('X\+ 1e999'\): duration must be a finite number of seconds, got inf",
        ),
        (
            "X+ 1; ; STOP 0",
            r"entry 2 \('STOP 0'\): duration must be > 0 \(only one-shot commands may take 0\) s",
        ),
        ("", r"command script is empty"),
        (" ;\n ; ", r"command script is empty"),
    ],
)
def test_bad_scripts_name_the_entry(text, message):
    with pytest.raises(CommandError, match=message):
        parse_command_script(text)


def test_one_shot_may_take_zero_but_not_negative():
    assert ScriptEntry(Command.VACUUM_OFF, 0).duration_s == 0.0
    with pytest.raises(CommandError, match=r"VACUUM_OFF: duration must be ≥ 0 s, got -0.1"):
        ScriptEntry(Command.VACUUM_OFF, -0.1)


def test_entry_validates_its_fields():
    with pytest.raises(CommandError, match=r"script entry: expected a Command, got 'X\+'"):
        ScriptEntry("X+", 1.0)
    with pytest.raises(
        CommandError,
        match=r"script entry X\+: duration must be a finite number of seconds, got True",
    ):
        ScriptEntry(Command.X_PLUS, True)
    with pytest.raises(CommandError, match="expected ScriptEntry items"):
        format_command_script(["X+ 1"])
    with pytest.raises(CommandError, match="expected text, got NoneType"):
        parse_command_script(None)
