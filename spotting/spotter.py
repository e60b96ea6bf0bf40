"""``Spotter``: the paper's two networks in series (II.C, Fig. 5) plus the minimum-active filter.

Per sample: features [x(t), x(t−n)] → input scaling → net 1 (communicative gestures). Net 1
accepts a pattern when its highest output reaches ``accept_threshold``; otherwise the pattern is a
non-gesture and nothing is sent. An accepted pattern goes to net 2 (non-gestures), which has
priority: if its highest output reaches ``reject_threshold`` the result is nothing. What survives
goes through :class:`~spotting.min_active.MinActiveFilter`. With ``stillness_window`` set, an
accepted pattern is dropped while the hand moves (:class:`~spotting.stillness.StillnessGate`,
``Stage.MOTION``), before net 2.

:meth:`Spotter.save` and :meth:`Spotter.load` read and write the model file of
:mod:`spotting.model_file`; a load gives bit-identical outputs and decisions.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from glove.io.recording import Recording
from glove.sample import GloveSample
from spotting.batch import run_batch
from spotting.config import SpotterConfig
from spotting.errors import SpottingError
from spotting.features import FeatureExtractor, Scaler
from spotting.min_active import MinActiveFilter
from spotting.mlp import MLP
from spotting.model_file import MAX_N_LAG, load_spotter, save_spotter
from spotting.spot import Spot, Stage
from spotting.spot_arrays import SpotArrays
from spotting.stillness import StillnessGate


class Spotter:
    """Online two-network gesture spotter.

    Args:
        net1: the gesture network (one output per gesture class).
        gesture_classes: net 1's class names, in output order.
        scaler: the input map fitted on the training features.
        config: the settings (thresholds, n_lag, filter k/m, …).
        net2: the non-gesture network, or ``None``.
        nongesture_classes: net 2's class names, in output order.
        meta: JSON-serialisable extras saved with the model (training summary, data files, …).
    """

    def __init__(
        self,
        net1: MLP,
        gesture_classes: Sequence[str],
        scaler: Scaler,
        config: SpotterConfig,
        net2: MLP | None = None,
        nongesture_classes: Sequence[str] = (),
        meta: dict | None = None,
    ):
        self.gesture_classes = tuple(str(c) for c in gesture_classes)
        self.nongesture_classes = tuple(str(c) for c in nongesture_classes)
        if net1.n_out != len(self.gesture_classes) or not self.gesture_classes:
            raise SpottingError(
                f"Spotter: net 1 has {net1.n_out} outputs but {len(self.gesture_classes)} "
                "gesture classes were given"
            )
        if net2 is None and self.nongesture_classes:
            raise SpottingError("Spotter: non-gesture classes given but no net 2")
        if net2 is not None and net2.n_out != len(self.nongesture_classes):
            raise SpottingError(
                f"Spotter: net 2 has {net2.n_out} outputs but {len(self.nongesture_classes)} "
                "non-gesture classes were given"
            )
        if len(set(self.gesture_classes) | set(self.nongesture_classes)) != len(
            self.gesture_classes
        ) + len(self.nongesture_classes):
            raise SpottingError("Spotter: class names must be unique across both nets")
        for name, net in (("net 1", net1), ("net 2", net2)):
            if net is not None and not np.all(np.isfinite(net.params)):
                raise SpottingError(f"Spotter: {name} has a non-finite weight")
            if net is not None and net.n_in != scaler.n_features:
                raise SpottingError(
                    f"Spotter: {name} has {net.n_in} inputs but the scaler maps "
                    f"{scaler.n_features} features"
                )
        if np.any(scaler.gain == 0):
            raise SpottingError("Spotter: a scaler gain is 0 (that feature would be ignored)")
        if not 0 <= config.n_lag <= MAX_N_LAG:
            raise SpottingError(
                f"Spotter: n_lag is {config.n_lag}, expected 0 to {MAX_N_LAG} samples"
            )
        self.net1, self.net2, self.scaler, self.config = net1, net2, scaler, config
        self.meta = dict(meta or {})
        self._features = FeatureExtractor(config.n_lag)
        self._filter = MinActiveFilter(config.min_active_k, config.release_m)
        self._gate: StillnessGate | None = None
        if config.stillness_window:
            if not config.stillness_deg_s:
                raise SpottingError(
                    "Spotter: config.stillness_window is set but stillness_deg_s is 0 "
                    "(the threshold is fitted by training; give it explicitly otherwise)"
                )
            self._gate = StillnessGate(config.stillness_window, config.stillness_deg_s)
        self._z = np.empty(scaler.n_features)
        self._zeros1 = np.zeros(net1.n_out)
        self._zeros1.setflags(write=False)
        self._offset = np.array(scaler.offset)
        self._gain = np.array(scaler.gain)
        self._acc = float(config.accept_threshold)
        self._rej = float(config.reject_threshold)
        self._last: str | None = None

    # ---------------------------------------------------------------------------------------------
    @property
    def n_lag(self) -> int:
        return self.config.n_lag

    def reset(self) -> None:
        """Start a new stream: empty the feature window and the filter."""
        self._features.reset()
        self._filter.reset()
        if self._gate is not None:
            self._gate.reset()
        self._last = None

    def push(self, sample: GloveSample) -> Spot:
        """One sample in, one decision out (never waits for future samples)."""
        return self._push(sample.t, sample.angles)

    def _push(self, t: float, angles: np.ndarray) -> Spot:
        f = self._features.push_view(angles)
        still = True if self._gate is None else self._gate.update(t, angles)
        y2 = None
        if f is None:
            y1 = self._zeros1
            candidate = decision = None
            rejected: Stage | None = Stage.NET1
        else:
            z = np.subtract(f, self._offset, out=self._z)
            z *= self._gain
            y1 = self.net1.forward_one(z)
            c = int(y1.argmax())
            if y1[c] >= self._acc:
                candidate = decision = self.gesture_classes[c]
                rejected = None
                if not still:
                    decision, rejected = None, Stage.MOTION
                elif self.net2 is not None:
                    y2 = self.net2.forward_one(z).copy()
                    if y2.max() >= self._rej:
                        decision, rejected = None, Stage.NET2
            else:
                candidate = decision = None
                rejected = Stage.NET1
        gesture = self._filter.update(decision)
        if decision is not None and gesture != decision:
            rejected = Stage.FILTER
        fresh = gesture is not None and gesture != self._last
        self._last = gesture
        return Spot(t, gesture, fresh, candidate, y1.copy(), y2, rejected)

    def run(
        self,
        recording: Recording,
        *,
        outputs: bool = True,
        progress: Callable[[int, int], None] | None = None,
    ) -> SpotArrays:
        """The decisions for every sample of ``recording`` from a reset, by the batch path.

        The decisions are identical to :meth:`run_online` (pushing the samples one by one); the
        net outputs agree with it to ~1e-15 (see :mod:`spotting.batch`). The online state of this
        spotter is not touched.

        Args:
            recording: the stream.
            outputs: keep both nets' outputs per sample (``False`` when only decisions matter).
            progress: optional ``progress(done, total)``, called every few thousand samples and
                at the end.
        """
        return run_batch(self, recording, outputs=outputs, progress=progress)

    def run_online(self, recording: Recording) -> list[Spot]:
        """Reset, then push every sample of ``recording`` in order: the online reference path."""
        self.reset()
        t, angles = recording.t, recording.angles
        return [self._push(float(t[i]), angles[i]) for i in range(len(recording))]

    # ---------------------------------------------------------------------------------------------
    def net_outputs(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Batch outputs of both nets for unscaled features (M, 44): ``(y1 (M, K1), y2 (M, K2) |
        None)``.

        For static data and analysis; floating-point results may differ from :meth:`push` in the
        last bit (matrix–matrix vs matrix–vector products), so streams go through
        :meth:`push`/:meth:`run`.
        """
        z = self.scaler.transform(features)
        y1 = self.net1.forward(z)
        return y1, (None if self.net2 is None else self.net2.forward(z))

    def decide(self, features: np.ndarray) -> list[str | None]:
        """Per-pattern decisions of the two nets (no filter) for unscaled features (M, 44)."""
        y1, y2 = self.net_outputs(features)
        c = y1.argmax(axis=1)
        ok = y1[np.arange(len(c)), c] >= self._acc
        if y2 is not None:
            ok &= ~(y2.max(axis=1) >= self._rej)
        return [
            self.gesture_classes[k] if a else None
            for k, a in zip(c.tolist(), ok.tolist(), strict=True)
        ]

    # ---------------------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the model file atomically (:mod:`spotting.model_file`); returns its path."""
        return save_spotter(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> Spotter:
        """Read a model file; every problem is a :class:`ModelFileError` naming the file."""
        return load_spotter(path, cls)
