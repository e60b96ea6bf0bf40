"""Jogging control: its settings and statuses, the safety scaling, the mink differential-IK
controller, the one control loop, the command-script runner and stored trajectories."""

from teleop.control.config import MAX_JOG_SPEED_MPS, JogConfig, JogMode
from teleop.control.controller import JogController
from teleop.control.loop import ControlLoop, TickState, Trace
from teleop.control.safety import SafetyScaling
from teleop.control.script_runner import JogRun, run_script
from teleop.control.status import JogStatus
from teleop.control.trajectory import Trajectory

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
