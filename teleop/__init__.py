"""The teleoperation stage: commands, the MuJoCo cell, jogging, the session, recording, the CLI.

Every name is imported on first use (PEP 562), so ``import teleop`` and the command line's
``--help`` stay fast: the cell, the jogging controller, the recorder and the script runner need
mujoco, mink or rerun, and even the command map needs the glove stage.
"""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
    from teleop.commands.command import Command
    from teleop.commands.command_map import CommandMap
    from teleop.commands.script import ScriptEntry, format_command_script, parse_command_script
    from teleop.control.config import JogConfig, JogMode
    from teleop.control.controller import JogController
    from teleop.control.loop import ControlLoop, TickState
    from teleop.control.script_runner import JogRun, run_script
    from teleop.control.status import JogStatus
    from teleop.control.trajectory import Trajectory
    from teleop.errors import CommandError, ControlError, ModelError, TeleopError
    from teleop.recording.errors import RecorderError
    from teleop.recording.reader import read_rrd
    from teleop.recording.recorder import Recorder
    from teleop.session import Session, SessionConfig, SessionError, SessionResult
    from teleop.sim.arm_model import ArmModel
    from teleop.sim.cell import Cell
    from teleop.sim.suction import SuctionConfig, SuctionResult

_LAZY: dict[str, str] = {
    "Command": "teleop.commands.command",
    "CommandMap": "teleop.commands.command_map",
    "ScriptEntry": "teleop.commands.script",
    "format_command_script": "teleop.commands.script",
    "parse_command_script": "teleop.commands.script",
    "CommandError": "teleop.errors",
    "ControlError": "teleop.errors",
    "ModelError": "teleop.errors",
    "TeleopError": "teleop.errors",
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
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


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
    "ArmModel",
    "Cell",
    "ControlLoop",
    "JogConfig",
    "JogController",
    "JogMode",
    "JogStatus",
    "TickState",
    "JogRun",
    "run_script",
    "Recorder",
    "RecorderError",
    "read_rrd",
    "Session",
    "SessionConfig",
    "SessionError",
    "SessionResult",
    "SuctionConfig",
    "SuctionResult",
    "Trajectory",
]
