"""The paper's experiments (Tests 1-4, Tables II-III) and the UC2017 leave-one-user-out protocol."""

from spotting.experiments.calibration import CALIBRATED_SIM_OVERRIDES, calibrated_sim
from spotting.experiments.enrollment_study import (
    CurvePoint,
    build_population_model,
    enrollment_curve,
)
from spotting.experiments.paper_tests import (
    CONFIG_NAMES,
    OURS_OVERRIDES,
    PAPER_MODES,
    PAPER_READING,
    TESTS,
    TestSpec,
    gestures_of,
    run_name,
    spotter_config,
)
from spotting.experiments.paper_values import PAPER_TESTS, PaperTest
from spotting.experiments.results import ConfigResult, TestResult
from spotting.experiments.runner import run_experiments, run_user
from spotting.experiments.settings import ExperimentSettings
from spotting.experiments.tables import (
    format_table_ii,
    format_table_iii,
    format_test4_time,
    results_to_json,
)
from spotting.experiments.uc2017_enrolled import evaluate_louo_enrolled
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo
from spotting.experiments.user_data import UserData, make_user_data, training_recordings

__all__ = [
    "CALIBRATED_SIM_OVERRIDES",
    "CONFIG_NAMES",
    "OURS_OVERRIDES",
    "PAPER_MODES",
    "PAPER_READING",
    "PAPER_TESTS",
    "TESTS",
    "ConfigResult",
    "CurvePoint",
    "ExperimentSettings",
    "LouoSettings",
    "PaperTest",
    "TestResult",
    "TestSpec",
    "UserData",
    "build_population_model",
    "calibrated_sim",
    "enrollment_curve",
    "evaluate_louo",
    "evaluate_louo_enrolled",
    "format_table_ii",
    "format_table_iii",
    "format_test4_time",
    "gestures_of",
    "make_user_data",
    "results_to_json",
    "run_experiments",
    "run_name",
    "run_user",
    "spotter_config",
    "training_recordings",
]
