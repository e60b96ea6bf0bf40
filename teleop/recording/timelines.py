"""The time lines of a recording, shared by the recorder and the reader."""

from __future__ import annotations

from typing import Final

__all__ = ["SAMPLE", "SIM_TIME"]

SIM_TIME: Final = "sim_time"
"""Seconds of the sample clock (a Rerun duration), on every entity that is logged over time."""

SAMPLE: Final = "sample"
"""The glove sample index (a Rerun sequence), on the glove streams only."""
