"""The button is read when a gesture starts to be reported, not on every sample."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from teleop.commands import ButtonLatch, Command, CommandMap


def test_a_button_change_during_a_report_keeps_the_gestures_meaning():
    latch = ButtonLatch(CommandMap.paper())
    # the hand leaves G10 (VACUUM_OFF, button released) pressing the button for the next jog
    assert latch.command("G10", False) is Command.VACUUM_OFF
    assert latch.command("G10", True) is Command.VACUUM_OFF  # not VACUUM_ON
    assert latch.command(None, True) is Command.NONE
    assert latch.command("G6", True) is Command.Z_PLUS
    assert latch.command("G6", False) is Command.Z_PLUS
    # shown again, the gesture takes the button it has then
    assert latch.command("G10", True) is Command.VACUUM_ON


def test_reset_forgets_the_report():
    latch = ButtonLatch(CommandMap.paper())
    assert latch.command("G2", True) is Command.X_PLUS
    latch.reset()
    assert latch.command("G2", False) is Command.RX_PLUS


@given(st.lists(st.tuples(st.sampled_from([None, "G1", "G2", "G10"]), st.booleans()), max_size=40))
def test_every_report_has_the_meaning_of_its_first_sample(stream):
    cmap = CommandMap.paper()
    latch = ButtonLatch(cmap)
    first_button = None
    prev = object()
    for gesture, button in stream:
        if gesture != prev:
            first_button = button
        assert latch.command(gesture, button) is cmap.lookup(gesture, first_button)
        prev = gesture
