"""The spotting stage: features, the paper's MLP, the two-network spotter, filters, metrics,
experiments."""

from spotting.config import NonGestures, SpotterConfig, Trainer
from spotting.errors import ModelFileError, SpottingError, TrainingDataError
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo
from spotting.features import N_FEATURES, FeatureExtractor, Scaler
from spotting.min_active import MinActiveFilter
from spotting.mlp import MLP, sigmoid
from spotting.spot import Spot, Stage
from spotting.spot_arrays import SpotArrays
from spotting.spotter import Spotter
from spotting.stillness import StillnessGate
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
    "MLP",
    "N_FEATURES",
    "BackpropMode",
    "BackpropMomentum",
    "FeatureExtractor",
    "IRpropPlus",
    "LouoSettings",
    "MinActiveFilter",
    "ModelFileError",
    "NonGestureSet",
    "NonGestures",
    "Scaler",
    "Spot",
    "SpotArrays",
    "Spotter",
    "SpotterConfig",
    "SpottingError",
    "Stage",
    "StillnessGate",
    "TrainReport",
    "Trainer",
    "TrainingDataError",
    "TrainingSet",
    "TrainingSummary",
    "build_training_set",
    "compare_trainers",
    "evaluate_louo",
    "sigmoid",
    "train_spotter",
]
