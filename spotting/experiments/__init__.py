"""The paper's experiments (Tests 1-4, Tables II-III) and the UC2017 leave-one-user-out protocol."""

from spotting.experiments.runner import ExperimentSettings, TestResult, run_experiments
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo

__all__ = ["ExperimentSettings", "LouoSettings", "TestResult", "evaluate_louo", "run_experiments"]
