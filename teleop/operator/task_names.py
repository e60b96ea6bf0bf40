"""The names of the operator's tasks (``glove-teleop demo --task NAME``).

In a module that imports nothing, so that the command line builds its parser without
:mod:`teleop.operator.tasks` (numpy); :data:`teleop.operator.tasks.TASKS` is keyed by these names.
"""

from __future__ import annotations

TASK_NAMES: tuple[str, ...] = ("pick-place", "poses", "all")
"""The keys of :data:`teleop.operator.tasks.TASKS`, in its order."""
