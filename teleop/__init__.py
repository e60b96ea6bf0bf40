"""The teleoperation stage: commands, the MuJoCo cell, jogging, the session, recording, the CLI.

The command names are imported at once; the names that need mujoco, mink or rerun (the cell, the
jogging controller, the recorder, the script runner) are imported on first use, so ``import teleop``
and the command line's ``--help`` stay fast.
"""

from importlib import import_module

from teleop.commands.command import Command
from teleop.commands.command_map import CommandMap
from teleop.commands.script import ScriptEntry, format_command_script, parse_command_script
from teleop.errors import CommandError, ControlError, ModelError, TeleopError

_LAZY = {
    "ArmModel": "teleop.sim.arm_model",
    "Cell": "teleop.sim.cell",
    "ControlLoop": "teleop.control.loop",
    "JogConfig": "teleop.control.config",
    "JogController": "teleop.control.controller",
    "JogMode": "teleop.control.config",
    "JogStatus": "teleop.control.status",
    "TickState": "teleop.control.loop",
    "JogRun": "teleop.control.script_runner",
    "run_script": "teleop.control.script_runner",
    "Recorder": "teleop.recording.recorder",
    "RecorderError": "teleop.recording.errors",
    "read_rrd": "teleop.recording.reader",
    "Session": "teleop.session",
    "SessionConfig": "teleop.session",
    "SessionError": "teleop.session",
    "SessionResult": "teleop.session",
    "SuctionConfig": "teleop.sim.suction",
    "SuctionResult": "teleop.sim.suction",
    "Trajectory": "teleop.control.trajectory",
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'teleop' has no attribute {name!r}")


__all__ = [
    "Command",
    "CommandError",
    "CommandMap",
    "ControlError",
    "ModelError",
    "ScriptEntry",
    "TeleopError",
    "format_command_script",
    "parse_command_script",
    *_LAZY,
]
