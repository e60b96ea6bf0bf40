"""The recording package's error."""

from __future__ import annotations

from teleop.errors import TeleopError

__all__ = ["RecorderError"]


class RecorderError(TeleopError):
    """A recording cannot be written or read, or a stream changed shape mid-recording."""
