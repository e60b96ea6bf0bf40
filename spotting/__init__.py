"""The spotting stage: features, the paper's MLP, the two-network spotter, filters, metrics, experiments."""

from spotting.config import SpotterConfig
from spotting.errors import ModelFileError, SpottingError, TrainingDataError
from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo
from spotting.features import N_FEATURES, FeatureExtractor, Scaler
from spotting.min_active import MinActiveFilter
from spotting.mlp import MLP, sigmoid
from spotting.spot import Spot
from spotting.spotter import Spotter
from spotting.training.nongestures import NonGestureSet
from spotting.training.pipeline import TrainingSummary, train_spotter
from spotting.training.trainers import (
    Adam,
    BackpropMomentum,
    IRpropPlus,
    TrainReport,
    compare_trainers,
)
from spotting.training.training_set import TrainingSet, build_training_set

__all__ = [
    "MLP",
    "N_FEATURES",
    "Adam",
    "BackpropMomentum",
    "FeatureExtractor",
    "IRpropPlus",
    "LouoSettings",
    "MinActiveFilter",
    "ModelFileError",
    "NonGestureSet",
    "Scaler",
    "Spot",
    "Spotter",
    "SpotterConfig",
    "SpottingError",
    "TrainReport",
    "TrainingDataError",
    "TrainingSet",
    "TrainingSummary",
    "build_training_set",
    "compare_trainers",
    "evaluate_louo",
    "sigmoid",
    "train_spotter",
]
