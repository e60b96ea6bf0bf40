"""The glove stage: sensor layout, samples, calibration, recordings and glove sources."""

from glove.calibration import Calibration
from glove.cyberglove.driver import CyberGloveII
from glove.datasets.uc2017 import UC2017Data, load_uc2017
from glove.errors import (
    CalibrationError,
    DatasetError,
    GloveError,
    GloveTimeoutError,
    GloveValueError,
    RecordingError,
    SerialGloveError,
)
from glove.io.csv_io import load_csv, save_csv
from glove.io.recording import NO_LABEL, Phase, Recording, load_recording
from glove.io.recording_writer import RecordingWriter, recover_recording
from glove.io.replay import ReplaySource
from glove.layout import CHANNEL_NAMES, CHANNELS, N_SENSORS, SAMPLE_PERIOD_S, Channel
from glove.sample import GloveSample
from glove.sim.handshapes import PAPER_GESTURES, TEST4_GESTURES, HandShape, load_library
from glove.sim.scripts import Script, Step, script_by_name
from glove.sim.simulated import SimConfig, SimulatedGlove, make_users, simulate, simulate_session
from glove.sim.synthetic_user import SyntheticUser
from glove.source import GloveSource, GloveStream, SourceClosedError

__all__ = [
    "CHANNELS",
    "CHANNEL_NAMES",
    "N_SENSORS",
    "NO_LABEL",
    "SAMPLE_PERIOD_S",
    "Calibration",
    "CalibrationError",
    "Channel",
    "DatasetError",
    "GloveError",
    "GloveSample",
    "GloveSource",
    "GloveStream",
    "GloveTimeoutError",
    "GloveValueError",
    "Phase",
    "Recording",
    "RecordingError",
    "SerialGloveError",
    "SourceClosedError",
    "PAPER_GESTURES",
    "TEST4_GESTURES",
    "HandShape",
    "Script",
    "SimConfig",
    "SimulatedGlove",
    "Step",
    "SyntheticUser",
    "load_library",
    "make_users",
    "script_by_name",
    "simulate",
    "simulate_session",
    "UC2017Data",
    "CyberGloveII",
    "RecordingWriter",
    "ReplaySource",
    "load_csv",
    "recover_recording",
    "save_csv",
    "load_recording",
    "load_uc2017",
]
