"""Training a spotter: training sets, non-gestures, trainers and the training pipeline."""

from spotting.training.enrollment import SensorMap, enroll, fit_sensor_map, hold_means
from spotting.training.nongestures import NonGestureSet
from spotting.training.pipeline import TrainingSummary, hold_speeds, train_spotter
from spotting.training.population import simulate_population, train_population
from spotting.training.trainers import (
    BackpropMode,
    BackpropMomentum,
    IRpropPlus,
    TrainReport,
    compare_trainers,
)
from spotting.training.training_set import TrainingSet, build_training_set

__all__ = [
    "BackpropMode",
    "BackpropMomentum",
    "IRpropPlus",
    "NonGestureSet",
    "SensorMap",
    "TrainReport",
    "TrainingSet",
    "TrainingSummary",
    "build_training_set",
    "compare_trainers",
    "enroll",
    "fit_sensor_map",
    "hold_means",
    "hold_speeds",
    "simulate_population",
    "train_population",
    "train_spotter",
]
