"""Table I: the robot commands, the gesture-and-button command map, and command scripts."""

from importlib import import_module
from typing import TYPE_CHECKING, Any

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


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(_LAZY[name]), name)
    globals()[name] = value  # once imported, a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


__all__ = [
    "ButtonLatch",
    "Command",
    "CommandMap",
    "ScriptEntry",
    "format_command_script",
    "parse_command_script",
]
