"""Rerun recordings: the recorder every stage logs to, and a reader for ``.rrd`` files."""

from teleop.recording.errors import RecorderError
from teleop.recording.reader import read_rrd
from teleop.recording.recorder import Recorder
from teleop.recording.timelines import SAMPLE, SIM_TIME

__all__ = ["SAMPLE", "SIM_TIME", "Recorder", "RecorderError", "read_rrd"]
