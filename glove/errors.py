"""Exceptions of the ``glove`` package: one base, specific subclasses, messages that say what was
expected."""

from __future__ import annotations


class GloveError(Exception):
    """Base of every error raised by ``glove``."""


class GloveValueError(GloveError, ValueError):
    """A value handed to the glove package is out of its domain (wrong shape, NaN, range)."""


class RecordingError(GloveError):
    """A recording file is missing, unreadable, malformed, or of an unknown version."""


class CalibrationError(GloveError):
    """A calibration is malformed (wrong length, zero gain, bad JSON)."""


class SerialGloveError(GloveError):
    """The serial CyberGlove II could not be opened, did not answer, or reported an error."""


class GloveTimeoutError(SerialGloveError):
    """No complete record arrived within the configured timeout."""


class DatasetError(GloveError):
    """An external dataset file (e.g. UC2017 CSV) is missing or malformed."""
