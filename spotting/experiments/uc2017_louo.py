"""Leave-one-user-out (LOUO) evaluation on the real CyberGlove II snapshots of UC2017 (SG24,
users 1–6).

For every user u: train on the other users, test on u. Two configurations:

* ``paper`` — the paper's net as it is: features [x(t), x(t−n)] with x(t−n) := x(t) (the snapshots
  have no time axis, so ``n_lag = 0``), from the **raw** sensor bytes with the input scaling fitted
  on the training users only (no knowledge of the test user); one 44-44-K sigmoid net,
  backpropagation α = β = 0.1, 10 000 full-batch epochs.
* ``ours`` — per-user standardisation: every user's raw bytes are z-scored with that user's own
  mean and spread per sensor. For the test user this uses only its *unlabelled* snapshots
  (transductive, as a calibration pose sequence would), never its labels. Then an ensemble of nets
  (outputs averaged), each trained by iRprop+ with weight decay on the patterns plus a copy with
  Gaussian input noise.

Metrics (percent): 24-way accuracy (argmax over 24 classes; pooled over all snapshots, and per
user), and the open set of the paper's two-net spotter: net 1 on classes 1–18 (19–24 as all-zero
negatives), net 2 on 19–24 (1–18 as negatives); a gesture snapshot is *recognised* when net 1
accepts its true class (highest output ≥ 0.5) and net 2 does not veto (highest output ≥ 0.5); a
non-gesture snapshot is *accepted* (a false accept) when some gesture is reported.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from glove.datasets.uc2017 import GESTURE_CLASSES, NON_GESTURE_CLASSES, UC2017Data
from spotting.blas_threads import blas_threads
from spotting.errors import SpottingError, TrainingDataError
from spotting.features import Scaler
from spotting.mlp import MLP
from spotting.training.trainers import BackpropMomentum, IRpropPlus

log = logging.getLogger(__name__)

Progress = Callable[[str], None]
"""``progress(message)``, called after each trained net."""


@dataclass(frozen=True)
class LouoSettings:
    """Settings of :func:`evaluate_louo`.

    Attributes:
        paper_epochs: backprop epochs of the paper's nets (10 000).
        ours_epochs: iRprop+ epochs of each of our nets.
        ensemble: nets per ensemble in ``ours``.
        noise: std of the Gaussian input noise added to the augmented copy (scaled units).
        weight_decay: iRprop+ weight decay of ``ours``.
        hidden: hidden units (44, the paper's).
        accept_threshold: net 1's accept threshold (open set).
        reject_threshold: net 2's veto threshold (open set).
        seed: seed of every initialisation and of the noise.
        configs: which configurations to run (``"paper"``, ``"ours"``).
    """

    paper_epochs: int = 10_000
    ours_epochs: int = 300
    ensemble: int = 3
    noise: float = 0.3
    weight_decay: float = 1e-4
    hidden: int = 44
    accept_threshold: float = 0.5
    reject_threshold: float = 0.5
    seed: int = 0
    configs: tuple[str, ...] = ("paper", "ours")

    def __post_init__(self) -> None:
        for name in ("paper_epochs", "ours_epochs", "ensemble", "hidden"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise SpottingError(f"LouoSettings.{name} must be a positive integer, got {v!r}")
        bad = [c for c in self.configs if c not in ("paper", "ours")]
        if bad or not self.configs:
            raise SpottingError(
                f"LouoSettings.configs: expected 'paper' and/or 'ours', got {list(self.configs)!r}"
            )


def per_user_standardise(raw: np.ndarray, user: np.ndarray) -> np.ndarray:
    """Z-score each sensor per user with that user's own (unlabelled) mean and std."""
    x = np.asarray(raw, dtype=np.float64)
    out = np.empty_like(x)
    for u in np.unique(user):
        m = user == u
        mu, sd = x[m].mean(0), x[m].std(0)
        out[m] = (x[m] - mu) / np.where(sd > 1e-6, sd, 1.0)
    return out


def _features(x: np.ndarray) -> np.ndarray:
    return np.concatenate(
        [x, x], axis=1
    )  # [x(t), x(t−n)] with x(t−n) := x(t): snapshots, no time axis


def _targets(gesture: np.ndarray, classes: np.ndarray) -> np.ndarray:
    t = (gesture[:, None] == classes[None, :]).astype(np.float64)
    return t  # rows of classes not in ``classes`` are all zero: the paper's negatives


class _Fitter:
    def __init__(self, config: str, s: LouoSettings, progress: Progress | None):
        self.config, self.s, self.progress = config, s, progress
        self.n_nets = 0
        self.seconds = 0.0

    def outputs(
        self, x_tr: np.ndarray, t_tr: np.ndarray, x_te: np.ndarray, stage: str
    ) -> np.ndarray:
        s = self.s
        t0 = time.perf_counter()
        k = t_tr.shape[1]
        if self.config == "paper":
            net = MLP(k, np.random.default_rng([s.seed, self.n_nets]), n_hidden=s.hidden)
            BackpropMomentum(0.1, 0.1, s.paper_epochs).fit(
                net, x_tr, t_tr, np.random.default_rng(s.seed)
            )
            y = net.forward(x_te)
        else:
            y = np.zeros((x_te.shape[0], k))
            for e in range(s.ensemble):
                rng = np.random.default_rng([s.seed, self.n_nets, e])
                net = MLP(k, rng, n_hidden=s.hidden)
                xa = np.concatenate([x_tr, x_tr + s.noise * rng.standard_normal(x_tr.shape)])
                ta = np.concatenate([t_tr, t_tr])
                IRpropPlus(s.ours_epochs, weight_decay=s.weight_decay).fit(net, xa, ta, rng)
                y += net.forward(x_te)
            y /= s.ensemble
        self.n_nets += 1
        dt = time.perf_counter() - t0
        self.seconds += dt
        if self.progress is not None:
            self.progress(f"{self.config} {stage} ({dt:.1f} s)")
        return y


def evaluate_louo(
    data: UC2017Data, settings: LouoSettings | None = None, *, progress: Progress | None = None
) -> dict:
    """Run the LOUO protocol (default settings: ``LouoSettings()``); returns the JSON document of
    the issue (percent), plus ``details``."""
    with blas_threads(1):
        return _evaluate(data, settings if settings is not None else LouoSettings(), progress)


def _evaluate(data: UC2017Data, settings: LouoSettings, progress: Progress | None) -> dict:
    users = data.users
    if len(users) < 2:
        raise TrainingDataError(
            f"leave-one-user-out needs at least 2 users, the data holds {len(users)}"
        )
    raw = data.raw.astype(np.float64)
    gesture = data.gesture.astype(np.int64)
    all_classes = np.arange(1, 25)
    g_classes = np.array(list(GESTURE_CLASSES))
    ng_classes = np.array(list(NON_GESTURE_CLASSES))
    inputs = {"paper": raw, "ours": per_user_standardise(raw, data.user)}
    louo: dict = {}
    open_set: dict = {}
    details: dict = {
        "users": [int(u) for u in users],
        "n_snapshots": len(data),
        "settings": {
            k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()
        },
        "seconds": {},
    }
    for config in settings.configs:
        fit = _Fitter(config, settings, progress)
        feats = _features(inputs[config])
        correct_all = 0
        per_user: dict[str, float] = {}
        rec_hits = rec_n = fa_hits = fa_n = 0
        open_per_user: dict[str, dict[str, float]] = {}
        for u in users:
            tr, te = data.user != u, data.user == u
            scaler = Scaler.fit(feats[tr])
            x_tr, x_te = scaler.transform(feats[tr]), scaler.transform(feats[te])
            g_tr, g_te = gesture[tr], gesture[te]
            # 24-way
            y = fit.outputs(x_tr, _targets(g_tr, all_classes), x_te, f"user {u}: 24-way")
            pred = all_classes[y.argmax(1)]
            ok = int(np.sum(pred == g_te))
            correct_all += ok
            per_user[str(u)] = 100.0 * ok / int(te.sum())
            # open set: the two nets in series
            y1 = fit.outputs(x_tr, _targets(g_tr, g_classes), x_te, f"user {u}: net 1")
            y2 = fit.outputs(x_tr, _targets(g_tr, ng_classes), x_te, f"user {u}: net 2")
            c = y1.argmax(1)
            accepted = (y1[np.arange(len(c)), c] >= settings.accept_threshold) & ~(
                y2.max(1) >= settings.reject_threshold
            )
            reported = np.where(accepted, g_classes[c], 0)
            is_g = np.isin(g_te, g_classes)
            r_hits, f_hits = (
                int(np.sum(reported[is_g] == g_te[is_g])),
                int(np.sum(reported[~is_g] != 0)),
            )
            rec_hits += r_hits
            rec_n += int(is_g.sum())
            fa_hits += f_hits
            fa_n += int((~is_g).sum())
            open_per_user[str(u)] = {
                "recognised": 100.0 * r_hits / max(1, int(is_g.sum())),
                "false_accept": 100.0 * f_hits / max(1, int((~is_g).sum())),
            }
            log.info(
                "%s user %s: 24-way %.1f %%, recognised %.1f %%, false accept %.1f %%",
                config,
                u,
                per_user[str(u)],
                open_per_user[str(u)]["recognised"],
                open_per_user[str(u)]["false_accept"],
            )
        louo[config] = {"accuracy": 100.0 * correct_all / len(data), "per_user": per_user}
        open_set[config] = {
            "recognised": 100.0 * rec_hits / max(1, rec_n),
            "false_accept": 100.0 * fa_hits / max(1, fa_n),
        }
        details["seconds"][config] = fit.seconds
        details.setdefault("open_set_per_user", {})[config] = open_per_user
    louo["open_set"] = open_set
    return {"louo": louo, "details": details}
