"""The simulated operator: a closed-loop person who teleoperates the cell by gestures, its tasks as
data, its ground truth, and the demo that runs it end to end."""

from teleop.operator.demo import DemoResult, demo_user, run_demo, train_demo_spotter
from teleop.operator.operator import Event, OperatorConfig, SimulatedOperator
from teleop.operator.perception import Perception
from teleop.operator.tasks import TASK_NAMES, TASKS, Goal, GoalKind, Scene, Task, task_by_name
from teleop.operator.truth import SpottingScore, decisions_per_sample, score_spotting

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
