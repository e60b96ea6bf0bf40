"""Jogging control: its settings and statuses, the safety scaling, the mink differential-IK
controller, the one control loop, the command-script runner and stored trajectories."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
    from teleop.control.config import MAX_JOG_SPEED_MPS, JogConfig, JogMode
    from teleop.control.controller import JogController
    from teleop.control.loop import ControlLoop, TickState, Trace
    from teleop.control.safety import SafetyScaling
    from teleop.control.script_runner import JogRun, run_script
    from teleop.control.status import JogStatus
    from teleop.control.trajectory import Trajectory

_LAZY: dict[str, str] = {
    "MAX_JOG_SPEED_MPS": "teleop.control.config",
    "JogConfig": "teleop.control.config",
    "JogMode": "teleop.control.config",
    "JogController": "teleop.control.controller",
    "ControlLoop": "teleop.control.loop",
    "TickState": "teleop.control.loop",
    "Trace": "teleop.control.loop",
    "SafetyScaling": "teleop.control.safety",
    "JogRun": "teleop.control.script_runner",
    "run_script": "teleop.control.script_runner",
    "JogStatus": "teleop.control.status",
    "Trajectory": "teleop.control.trajectory",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = [
    "MAX_JOG_SPEED_MPS",
    "ControlLoop",
    "JogConfig",
    "JogController",
    "JogMode",
    "JogRun",
    "JogStatus",
    "SafetyScaling",
    "TickState",
    "Trace",
    "Trajectory",
    "run_script",
]
