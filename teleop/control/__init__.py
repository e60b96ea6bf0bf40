"""Jogging control: the mink differential-IK controller, its statuses, and the control loop."""

from teleop.control.jogging import JogConfig, JogController, JogMode, JogStatus
from teleop.control.script_runner import JogRun, run_script
from teleop.control.trajectory import Trajectory

__all__ = [
    "JogConfig",
    "JogController",
    "JogMode",
    "JogRun",
    "JogStatus",
    "Trajectory",
    "run_script",
]
