"""Table I: the robot commands, the gesture-and-button command map, and command scripts."""

from teleop.commands.command import Command
from teleop.commands.command_map import CommandMap
from teleop.commands.script import ScriptEntry, format_command_script, parse_command_script

__all__ = ["Command", "CommandMap", "ScriptEntry", "format_command_script", "parse_command_script"]
