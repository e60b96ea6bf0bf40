"""The simulated operator: a closed-loop person who teleoperates the cell by gestures, its tasks as
data, its ground truth, and the demo that runs it end to end."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
    from teleop.operator.demo import DemoResult, demo_user, run_demo, train_demo_spotter
    from teleop.operator.operator import Event, OperatorConfig, SimulatedOperator
    from teleop.operator.perception import Perception
    from teleop.operator.tasks import TASK_NAMES, TASKS, Goal, GoalKind, Scene, Task, task_by_name
    from teleop.operator.truth import SpottingScore, decisions_per_sample, score_spotting

_LAZY: dict[str, str] = {
    "DemoResult": "teleop.operator.demo",
    "demo_user": "teleop.operator.demo",
    "run_demo": "teleop.operator.demo",
    "train_demo_spotter": "teleop.operator.demo",
    "Event": "teleop.operator.operator",
    "OperatorConfig": "teleop.operator.operator",
    "SimulatedOperator": "teleop.operator.operator",
    "Perception": "teleop.operator.perception",
    "TASK_NAMES": "teleop.operator.tasks",
    "TASKS": "teleop.operator.tasks",
    "Goal": "teleop.operator.tasks",
    "GoalKind": "teleop.operator.tasks",
    "Scene": "teleop.operator.tasks",
    "Task": "teleop.operator.tasks",
    "task_by_name": "teleop.operator.tasks",
    "SpottingScore": "teleop.operator.truth",
    "decisions_per_sample": "teleop.operator.truth",
    "score_spotting": "teleop.operator.truth",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = [
    "TASKS",
    "TASK_NAMES",
    "DemoResult",
    "Event",
    "Goal",
    "GoalKind",
    "OperatorConfig",
    "Perception",
    "Scene",
    "SimulatedOperator",
    "SpottingScore",
    "Task",
    "decisions_per_sample",
    "demo_user",
    "run_demo",
    "score_spotting",
    "task_by_name",
    "train_demo_spotter",
]
