"""The spotting stage: features, the paper's MLP, the two-network spotter, filters, metrics,
experiments."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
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

_LAZY: dict[str, str] = {
    "NonGestures": "spotting.config",
    "SpotterConfig": "spotting.config",
    "Trainer": "spotting.config",
    "ModelFileError": "spotting.errors",
    "SpottingError": "spotting.errors",
    "TrainingDataError": "spotting.errors",
    "LouoSettings": "spotting.experiments.uc2017_louo",
    "evaluate_louo": "spotting.experiments.uc2017_louo",
    "N_FEATURES": "spotting.features",
    "FeatureExtractor": "spotting.features",
    "Scaler": "spotting.features",
    "MinActiveFilter": "spotting.min_active",
    "MLP": "spotting.mlp",
    "sigmoid": "spotting.mlp",
    "Spot": "spotting.spot",
    "Stage": "spotting.spot",
    "SpotArrays": "spotting.spot_arrays",
    "Spotter": "spotting.spotter",
    "StillnessGate": "spotting.stillness",
    "NonGestureSet": "spotting.training.nongestures",
    "TrainingSummary": "spotting.training.pipeline",
    "train_spotter": "spotting.training.pipeline",
    "BackpropMode": "spotting.training.trainers",
    "BackpropMomentum": "spotting.training.trainers",
    "IRpropPlus": "spotting.training.trainers",
    "TrainReport": "spotting.training.trainers",
    "compare_trainers": "spotting.training.trainers",
    "TrainingSet": "spotting.training.training_set",
    "build_training_set": "spotting.training.training_set",
}
"""The submodule that defines each public name, imported on first use (PEP 562): importing the
package imports none of them, so the command line builds its parser without the heavy ones."""


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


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
