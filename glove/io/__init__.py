"""Glove data on disk: the recording file, the chunked writer, CSV and replay."""

from glove.io.csv_io import load_csv, save_csv
from glove.io.recording import NO_LABEL, Phase, Recording, load_recording
from glove.io.recording_writer import RecordingWriter, recover_recording
from glove.io.replay import ReplaySource

__all__ = [
    "NO_LABEL",
    "Phase",
    "Recording",
    "RecordingWriter",
    "ReplaySource",
    "load_csv",
    "load_recording",
    "recover_recording",
    "save_csv",
]
