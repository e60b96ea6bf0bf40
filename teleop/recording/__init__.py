"""Rerun recordings: the recorder every stage logs to, and a reader for ``.rrd`` files."""

from teleop.recording.recorder import Recorder, RecorderError, read_rrd

__all__ = ["Recorder", "RecorderError", "read_rrd"]
