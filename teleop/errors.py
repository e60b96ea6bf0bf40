"""Exceptions of the ``teleop`` package."""

from __future__ import annotations


class TeleopError(Exception):
    """Base of every error raised by ``teleop``."""


class CommandError(TeleopError):
    """An unknown command name, a malformed command script or command-map table."""


class ModelError(TeleopError):
    """An MJCF model is missing, fails to compile, or lacks a body, site, joint or actuator."""


class ControlError(TeleopError):
    """The control loop cannot run: a control period that is not whole physics steps."""
