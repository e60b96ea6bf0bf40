"""Rerun recordings: the recorder every stage logs to, its layouts and sinks, the experiment files,
and a reader for ``.rrd`` files."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
    from teleop.recording.blueprint import cell_blueprint, experiment_blueprint
    from teleop.recording.errors import RecorderError
    from teleop.recording.experiment import write_experiment
    from teleop.recording.reader import read_rrd
    from teleop.recording.recorder import Recorder
    from teleop.recording.sinks import ViewerTarget, partial_path
    from teleop.recording.timelines import SAMPLE, SIM_TIME

_LAZY: dict[str, str] = {
    "cell_blueprint": "teleop.recording.blueprint",
    "experiment_blueprint": "teleop.recording.blueprint",
    "RecorderError": "teleop.recording.errors",
    "write_experiment": "teleop.recording.experiment",
    "read_rrd": "teleop.recording.reader",
    "Recorder": "teleop.recording.recorder",
    "ViewerTarget": "teleop.recording.sinks",
    "partial_path": "teleop.recording.sinks",
    "SAMPLE": "teleop.recording.timelines",
    "SIM_TIME": "teleop.recording.timelines",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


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
