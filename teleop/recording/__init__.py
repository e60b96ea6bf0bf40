"""Rerun recordings: the recorder every stage logs to, its layouts and sinks, the experiment files,
and a reader for ``.rrd`` files."""

from teleop.recording.blueprint import cell_blueprint, experiment_blueprint
from teleop.recording.errors import RecorderError
from teleop.recording.experiment import write_experiment
from teleop.recording.reader import read_rrd
from teleop.recording.recorder import Recorder
from teleop.recording.sinks import ViewerTarget, partial_path
from teleop.recording.timelines import SAMPLE, SIM_TIME

__all__ = [
    "SAMPLE",
    "SIM_TIME",
    "Recorder",
    "RecorderError",
    "ViewerTarget",
    "cell_blueprint",
    "experiment_blueprint",
    "partial_path",
    "read_rrd",
    "write_experiment",
]
