"""Training a spotter: training sets, non-gestures, trainers and the training pipeline."""

from spotting.training.nongestures import NonGestureSet
from spotting.training.pipeline import TrainingSummary, train_spotter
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
    "TrainReport",
    "TrainingSet",
    "TrainingSummary",
    "build_training_set",
    "compare_trainers",
    "train_spotter",
]
