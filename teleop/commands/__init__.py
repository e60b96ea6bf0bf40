"""Table I: the robot commands, the gesture-and-button command map, and command scripts."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
    from teleop.commands.button_latch import ButtonLatch
    from teleop.commands.command import Command
    from teleop.commands.command_map import CommandMap
    from teleop.commands.script import ScriptEntry, format_command_script, parse_command_script

_LAZY: dict[str, str] = {
    "ButtonLatch": "teleop.commands.button_latch",
    "Command": "teleop.commands.command",
    "CommandMap": "teleop.commands.command_map",
    "ScriptEntry": "teleop.commands.script",
    "format_command_script": "teleop.commands.script",
    "parse_command_script": "teleop.commands.script",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = [
    "ButtonLatch",
    "Command",
    "CommandMap",
    "ScriptEntry",
    "format_command_script",
    "parse_command_script",
]
