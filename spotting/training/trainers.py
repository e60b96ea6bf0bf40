"""Trainers for :class:`spotting.mlp.MLP`: the paper's backpropagation with momentum, and a fast
one (iRprop+).

All trainers share one interface, ``fit(mlp, X, T, rng) -> TrainReport``, update ``mlp`` in place
and report the loss as the **mean over patterns of eq. 1** (E/N, N = number of patterns) so that
figures are comparable between data sets of different sizes.

How we read the paper's "trained 10 000 times" (III): 10 000 **epochs of full-batch updates**. One
iteration presents every training pattern once, accumulates the back-propagated gradient (eqs. 3–6),
and changes every weight once by eqs. 7–9::

    Δw(t) = −α ∂Ē/∂w + β Δw(t−1),     w(t+1) = w(t) + Δw(t),      α = β = 0.1

with Ē = E/N, the eq. 1 loss averaged over the N patterns. Why: (1) the paper trains on a small set
(20 demonstrations per gesture), for which "iterations" most naturally counts passes over the whole
set; (2) averaging rather than summing keeps α = 0.1 meaningful whatever N is (with the summed
gradient the step grows with the data and diverges for a few thousand patterns); (3) it vectorises,
so 10 000 iterations take seconds, not the minutes of 10 000 × N per-pattern updates. The
per-pattern (online) reading is available as ``BackpropMomentum(mode=BackpropMode.ONLINE)`` for
comparison; it applies eqs. 7–9 after every pattern in a shuffled order, each epoch.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spotting.blas_threads import blas_threads
from spotting.config import BackpropMode
from spotting.errors import SpottingError, TrainingDataError
from spotting.mlp import MLP

log = logging.getLogger(__name__)

ProgressFn = Callable[[int, int, float], None]
"""``progress(epoch, epochs, mean_loss)``, called now and then during training."""


@dataclass(frozen=True, eq=False)
class TrainReport:
    """What a trainer did.

    Attributes:
        trainer: the trainer's name (``"backprop"`` or ``"irprop+"``).
        epochs: epochs actually run (fewer than asked when ``target_loss`` was reached).
        loss_curve: (epochs,) mean eq.-1 loss E/N at the start of each epoch.
        final_loss: mean eq.-1 loss E/N after the last update.
        seconds: wall-clock training time [s].
        n_patterns: N, the number of training patterns.
        reached_target: whether training stopped because ``target_loss`` was reached.
    """

    trainer: str
    epochs: int
    loss_curve: np.ndarray = field(repr=False)
    final_loss: float
    seconds: float
    n_patterns: int
    reached_target: bool = False

    def to_dict(self) -> dict:
        return {
            "trainer": self.trainer,
            "epochs": self.epochs,
            "final_loss": self.final_loss,
            "seconds": self.seconds,
            "n_patterns": self.n_patterns,
            "reached_target": self.reached_target,
        }


def _check_data(mlp: MLP, x: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.ascontiguousarray(x, dtype=np.float64)
    t = np.ascontiguousarray(t, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != mlp.n_in:
        raise TrainingDataError(f"training inputs must have shape (N, {mlp.n_in}), got {x.shape}")
    if x.shape[0] == 0:
        raise TrainingDataError("no training patterns (N = 0)")
    if t.shape != (x.shape[0], mlp.n_out):
        raise TrainingDataError(
            f"training targets must have shape ({x.shape[0]}, {mlp.n_out}), got {t.shape}"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(t))):
        raise TrainingDataError("training inputs and targets must be finite")
    return x, t


def _positive_int(name: str, v: object) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise SpottingError(f"{name} must be a positive integer, got {v!r}")
    return int(v)


def _positive(name: str, v: object, *, allow_zero: bool = False) -> float:
    try:
        f = float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SpottingError(f"{name} must be a number, got {v!r}") from None
    if not np.isfinite(f) or f < 0 or (f == 0 and not allow_zero):
        raise SpottingError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")
    return f


class _Trainer:
    name = "trainer"

    def __init__(
        self,
        epochs: int,
        target_loss: float | None,
        progress: ProgressFn | None,
        weight_decay: float = 0.0,
    ):
        self.epochs = _positive_int(f"{self.name} epochs", epochs)
        self.weight_decay = _positive(f"{self.name} weight_decay", weight_decay, allow_zero=True)
        self.target_loss = (
            None
            if target_loss is None
            else _positive(f"{self.name} target_loss", target_loss, allow_zero=True)
        )
        self.progress = progress

    def fit(
        self, mlp: MLP, x: np.ndarray, t: np.ndarray, rng: np.random.Generator | None = None
    ) -> TrainReport:
        """Train ``mlp`` in place on inputs ``x`` (N, n_in) and targets ``t`` (N, n_out).

        Runs with a single BLAS thread (:func:`spotting.blas_threads.blas_threads`): these matrices
        are too small for threads to pay, and on a loaded machine threads slow training down ~9x.
        """
        x, t = _check_data(mlp, x, t)
        rng = rng if rng is not None else np.random.default_rng(0)
        with blas_threads(1):
            return self._fit(mlp, x, t, rng)

    def _fit(self, mlp: MLP, x: np.ndarray, t: np.ndarray, rng: np.random.Generator) -> TrainReport:
        raise NotImplementedError

    def _objective(self, mlp: MLP, x: np.ndarray, t: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(mean eq.-1 loss, penalised objective, gradient of the objective); the penalty is
        ½·weight_decay·‖W‖² over the weight matrices (not the biases)."""
        n = x.shape[0]
        loss, g = mlp.loss_and_gradient(x, t)
        loss /= n
        g /= n
        obj = loss
        if self.weight_decay:
            lam = self.weight_decay
            obj += 0.5 * lam * (float(np.sum(mlp.W1 * mlp.W1)) + float(np.sum(mlp.W2 * mlp.W2)))
            mask = mlp.weight_mask()
            g += lam * mlp.params * mask
        return loss, obj, g

    def _tick(self, epoch: int, loss: float) -> None:
        if self.progress is not None and (epoch % 100 == 0 or epoch == self.epochs):
            self.progress(epoch, self.epochs, loss)

    def _report(self, mlp: MLP, x, t, curve, t0, reached) -> TrainReport:
        n = x.shape[0]
        final = mlp.loss(x, t) / n
        seconds = time.perf_counter() - t0
        log.debug("%s: %d epochs, mean loss %.6g, %.2f s", self.name, len(curve), final, seconds)
        return TrainReport(self.name, len(curve), np.asarray(curve), final, seconds, n, reached)


class BackpropMomentum(_Trainer):
    """The paper's trainer (eqs. 2–9): gradient descent with learning rate α and momentum β.

    Args:
        alpha: learning rate α (paper: 0.1).
        beta: momentum β (paper: 0.1).
        epochs: iterations (paper: 10 000); see the module docstring for how they are read.
        mode: :attr:`BackpropMode.BATCH` (default, one update per epoch with the mean gradient) or
            :attr:`BackpropMode.ONLINE` (one update per pattern, shuffled every epoch with
            ``rng``); the words ``"batch"``/``"online"`` are accepted too.
        target_loss: stop early once the mean loss E/N is at or below this.
        progress: optional ``progress(epoch, epochs, mean_loss)``.
        reference: online mode only: run the NumPy loop (the reference implementation, ~6x
            slower) instead of the compiled kernel of :mod:`spotting.training.online_backprop`;
            both give the same weights to rounding.
    """

    name = "backprop"

    def __init__(
        self,
        alpha: float = 0.1,
        beta: float = 0.1,
        epochs: int = 10_000,
        *,
        mode: BackpropMode | str = BackpropMode.BATCH,
        target_loss: float | None = None,
        progress: ProgressFn | None = None,
        reference: bool = False,
    ):
        super().__init__(epochs, target_loss, progress)
        self.reference = bool(reference)
        self.alpha = _positive("backprop alpha", alpha)
        self.beta = _positive("backprop beta", beta, allow_zero=True)
        if self.beta >= 1:
            raise SpottingError(f"backprop beta (momentum) must be < 1, got {beta!r}")
        try:
            self.mode = BackpropMode(mode)
        except ValueError:
            raise SpottingError(
                f"backprop mode must be 'batch' or 'online', got {mode!r}"
            ) from None

    def _fit(self, mlp: MLP, x: np.ndarray, t: np.ndarray, rng: np.random.Generator) -> TrainReport:
        n = x.shape[0]
        t0 = time.perf_counter()
        dw = np.zeros(mlp.n_params)
        curve: list[float] = []
        reached = False
        compiled = self.mode is BackpropMode.ONLINE and not self.reference
        if compiled:  # imported here: numba's import and cache load cost ~0.4 s, paid only if used
            from spotting.training.online_backprop import online_backprop_epoch
        for epoch in range(1, self.epochs + 1):
            if compiled:  # the compiled per-pattern loop (same order, same rng draws)
                loss = mlp.loss(x, t)
                online_backprop_epoch(
                    mlp.params,
                    dw,
                    x,
                    t,
                    rng.permutation(n),
                    n_hidden=mlp.n_hidden,
                    alpha=self.alpha,
                    beta=self.beta,
                )
            elif self.mode is BackpropMode.BATCH:
                loss, g = mlp.loss_and_gradient(x, t)
                dw *= self.beta
                dw -= (self.alpha / n) * g
                mlp.params += dw
            else:
                loss = mlp.loss(x, t)
                for p in rng.permutation(n):
                    _, g = mlp.loss_and_gradient(x[p : p + 1], t[p : p + 1])
                    dw *= self.beta
                    dw -= self.alpha * g
                    mlp.params += dw
            curve.append(loss / n)
            self._tick(epoch, loss / n)
            if self.target_loss is not None and loss / n <= self.target_loss:
                reached = True
                break
        return self._report(mlp, x, t, curve, t0, reached)


class IRpropPlus(_Trainer):
    """Full-batch iRprop+ (Igel & Hüsken 2000): per-weight step sizes adapted from gradient signs.

    Scale-free (no learning rate to tune) and, with weight backtracking when the loss rises, robust;
    typically reaches the paper trainer's 10 000-epoch loss in a few hundred epochs.
    """

    name = "irprop+"

    def __init__(
        self,
        epochs: int = 500,
        *,
        eta_plus: float = 1.2,
        eta_minus: float = 0.5,
        step_init: float = 0.0125,
        step_min: float = 1e-8,
        step_max: float = 1.0,
        weight_decay: float = 0.0,
        target_loss: float | None = None,
        progress: ProgressFn | None = None,
    ):
        super().__init__(epochs, target_loss, progress, weight_decay)
        self.eta_plus = _positive("irprop eta_plus", eta_plus)
        self.eta_minus = _positive("irprop eta_minus", eta_minus)
        if not (self.eta_minus < 1 < self.eta_plus):
            raise SpottingError(
                f"irprop needs eta_minus < 1 < eta_plus, got {eta_minus!r}, {eta_plus!r}"
            )
        self.step_init = _positive("irprop step_init", step_init)
        self.step_min = _positive("irprop step_min", step_min, allow_zero=True)
        self.step_max = _positive("irprop step_max", step_max)

    def _fit(self, mlp: MLP, x: np.ndarray, t: np.ndarray, rng: np.random.Generator) -> TrainReport:
        t0 = time.perf_counter()
        step = np.full(mlp.n_params, self.step_init)
        g_prev = np.zeros(mlp.n_params)
        dw_prev = np.zeros(mlp.n_params)
        loss_prev = np.inf
        curve: list[float] = []
        reached = False
        for epoch in range(1, self.epochs + 1):
            loss, obj, g = self._objective(mlp, x, t)
            curve.append(loss)
            self._tick(epoch, loss)
            if self.target_loss is not None and loss <= self.target_loss:
                reached = True
                break
            s = g_prev * g
            up, down = s > 0, s < 0
            step[up] = np.minimum(step[up] * self.eta_plus, self.step_max)
            step[down] = np.maximum(step[down] * self.eta_minus, self.step_min)
            dw = -np.sign(g) * step
            if obj > loss_prev:  # iRprop+: undo the last step of the weights whose gradient flipped
                dw[down] = -dw_prev[down]
            else:
                dw[down] = 0.0
            g[down] = 0.0
            mlp.params += dw
            g_prev, dw_prev, loss_prev = g, dw, obj
        return self._report(mlp, x, t, curve, t0, reached)


def compare_trainers(
    x: np.ndarray, t: np.ndarray, *, seed: int = 0, epochs: int = 10_000, fast_epochs: int = 2000
) -> dict[str, TrainReport]:
    """The paper's backprop (``epochs`` epochs) and iRprop+ started from the same initial weights
    and stopped as soon as it reaches backprop's final loss (at most ``fast_epochs``): same data,
    loss reached, seconds. Returns ``{"backprop": report, "irprop+": report}``."""
    x = np.asarray(x, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    start = MLP(t.shape[1], np.random.default_rng(seed), n_in=x.shape[1])
    slow = BackpropMomentum(0.1, 0.1, epochs).fit(start.copy(), x, t, np.random.default_rng(seed))
    fast = IRpropPlus(fast_epochs, target_loss=slow.final_loss).fit(
        start.copy(), x, t, np.random.default_rng(seed)
    )
    return {"backprop": slow, "irprop+": fast}
