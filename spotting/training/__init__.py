"""Training a spotter: training sets, non-gestures, trainers and the training pipeline."""

from typing import TYPE_CHECKING

from glove.lazy_exports import lazy_exports

if TYPE_CHECKING:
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

_LAZY: dict[str, str] = {
    "SensorMap": "spotting.training.enrollment",
    "enroll": "spotting.training.enrollment",
    "fit_sensor_map": "spotting.training.enrollment",
    "hold_means": "spotting.training.enrollment",
    "NonGestureSet": "spotting.training.nongestures",
    "TrainingSummary": "spotting.training.pipeline",
    "hold_speeds": "spotting.training.pipeline",
    "train_spotter": "spotting.training.pipeline",
    "simulate_population": "spotting.training.population",
    "train_population": "spotting.training.population",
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
