"""Jobs for the dispatcher tests (module level: spawned workers import them)."""

from __future__ import annotations

import os
import time
from pathlib import Path


def write_pid_and_sleep(folder: str, i: int, seconds: float) -> int:
    """Write this worker's pid to ``folder/pid-<i>``, then sleep ``seconds``."""
    (Path(folder) / f"pid-{i}").write_text(str(os.getpid()))
    time.sleep(seconds)
    return i
