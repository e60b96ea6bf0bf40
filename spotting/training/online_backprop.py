"""The paper's per-pattern (online) backpropagation with momentum, compiled with numba.

Equations 7–9 of the paper, applied after **every pattern** p (not once per epoch)::

    Δw(t) = −α ∂E_p/∂w + β Δw(t−1),     w(t+1) = w(t) + Δw(t),      α = β = 0.1

with E_p = ½ Σ_k (T_pk − y_pk)² the eq.-1 loss of pattern p and the gradient of
:meth:`spotting.mlp.MLP.loss_and_gradient` for one pattern. The momentum Δw carries over from one
pattern to the next and from one epoch to the next, exactly as in the NumPy reference loop of
:class:`spotting.training.trainers.BackpropMomentum` (``mode="online"``): same operations in the
same order, so the weights agree with the reference to rounding (the dot products sum in a
different order than BLAS, and σ is written with exp rather than tanh; measured: 8e-16 after 5
epochs on 44-44-30, see the tests).

Why numba: the loop is 1 816 tiny (44-44-30) forward/backward passes per epoch, each followed by
an update of all 3 330 weights; NumPy pays its per-call overhead a dozen times per pattern (57 ms
per epoch on Test 4's net 1), a compiled loop does not. The kernel works on the flat ``MLP.params``
layout in place and allocates nothing per pattern; ``cache=True`` keeps the compiled code on disk
(``__pycache__``) so only the first run on a machine pays the compilation (about 1–2 s).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from spotting.errors import SpottingError

__all__ = ["online_backprop_epoch", "warm_up"]


# reassoc + contract let LLVM vectorise the dot products (AVX FMA): 7.3 -> 6.0 ms per epoch on
# 44-44-30 x 1 816 patterns; no nnan/ninf, so exp overflow (a saturated unit) stays exact.
@numba.njit(cache=True, nogil=True, boundscheck=False, fastmath={"reassoc", "contract"})
def _epoch(
    params: np.ndarray,
    dw: np.ndarray,
    x: np.ndarray,
    t: np.ndarray,
    order: np.ndarray,
    n_hidden: int,
    alpha: float,
    beta: float,
) -> None:  # pragma: no cover - compiled; covered through online_backprop_epoch
    n_in = x.shape[1]
    n_out = t.shape[1]
    o_b1 = n_in * n_hidden
    o_w2 = o_b1 + n_hidden
    o_b2 = o_w2 + n_hidden * n_out
    h = np.empty(n_hidden)
    y = np.empty(n_out)
    d_out = np.empty(n_out)
    d_hid = np.empty(n_hidden)
    for q in range(order.shape[0]):
        p = order[q]
        # forward: h = σ(x W1 + b1), y = σ(h W2 + b2), σ(a) = 1 / (1 + e^−a) (spotting.mlp
        # writes the same function with tanh, which costs 5 ms of an epoch here: exp is 4x cheaper)
        for j in range(n_hidden):
            h[j] = 0.0
        for i in range(n_in):
            xi = x[p, i]
            base = i * n_hidden
            for j in range(n_hidden):
                h[j] += xi * params[base + j]
        for j in range(n_hidden):
            h[j] = 1.0 / (1.0 + math.exp(-(h[j] + params[o_b1 + j])))
        for k in range(n_out):
            y[k] = 0.0
        for j in range(n_hidden):
            hj = h[j]
            base = o_w2 + j * n_out
            for k in range(n_out):
                y[k] += hj * params[base + k]
        for k in range(n_out):
            yk = 1.0 / (1.0 + math.exp(-(y[k] + params[o_b2 + k])))
            y[k] = yk
            d_out[k] = ((yk - t[p, k]) * yk) * (1.0 - yk)
        # backward: δ_hid from row j of W2 as it was in the forward pass, then that row's update
        # (eqs. 7-9: dw = β dw − α g; w += dw), one pass over W2
        for j in range(n_hidden):
            s = 0.0
            hj = h[j]
            base = o_w2 + j * n_out
            for k in range(n_out):
                m = base + k
                s += d_out[k] * params[m]
                d = beta * dw[m] - alpha * (hj * d_out[k])
                dw[m] = d
                params[m] += d
            d_hid[j] = (s * hj) * (1.0 - hj)
        # the same update for W1, b1, b2
        for i in range(n_in):
            xi = x[p, i]
            base = i * n_hidden
            for j in range(n_hidden):
                m = base + j
                d = beta * dw[m] - alpha * (xi * d_hid[j])
                dw[m] = d
                params[m] += d
        for j in range(n_hidden):
            m = o_b1 + j
            d = beta * dw[m] - alpha * d_hid[j]
            dw[m] = d
            params[m] += d
        for k in range(n_out):
            m = o_b2 + k
            d = beta * dw[m] - alpha * d_out[k]
            dw[m] = d
            params[m] += d


def _f64_vector(name: str, a: np.ndarray, n: int) -> None:
    if not (
        isinstance(a, np.ndarray)
        and a.dtype == np.float64
        and a.shape == (n,)
        and a.flags.c_contiguous
        and a.flags.writeable
    ):
        shape = getattr(a, "shape", None)
        dtype = getattr(a, "dtype", type(a).__name__)
        raise SpottingError(
            f"online backprop: {name} must be a writeable contiguous float64 array of shape "
            f"({n},), got {dtype} {shape}"
        )


def online_backprop_epoch(
    params: np.ndarray,
    dw: np.ndarray,
    x: np.ndarray,
    t: np.ndarray,
    order: np.ndarray,
    *,
    n_hidden: int,
    alpha: float,
    beta: float,
) -> None:
    """One epoch of per-pattern backprop with momentum, in place on ``params`` and ``dw``.

    Args:
        params: the flat weight vector in the :class:`spotting.mlp.MLP` layout (W1, b1, W2, b2),
            float64, updated in place.
        dw: the momentum Δw(t−1), same shape, updated in place (carry it to the next epoch).
        x: inputs (N, n_in) float64. t: targets (N, n_out) float64.
        order: the pattern indices in presentation order (any integer array of indices < N).
        n_hidden: hidden units (the layout of ``params`` depends on it).
        alpha: learning rate α. beta: momentum β.

    Raises:
        SpottingError: on shapes or dtypes that do not fit the layout.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    t = np.ascontiguousarray(t, dtype=np.float64)
    order = np.ascontiguousarray(order, dtype=np.int64)
    if x.ndim != 2 or t.ndim != 2 or x.shape[0] != t.shape[0]:
        raise SpottingError(
            f"online backprop: x (N, n_in) and t (N, n_out) must have the same N, "
            f"got {x.shape} and {t.shape}"
        )
    n_in, n_out = x.shape[1], t.shape[1]
    n_params = n_in * n_hidden + n_hidden + n_hidden * n_out + n_out
    _f64_vector("params", params, n_params)
    _f64_vector("dw", dw, n_params)
    if order.ndim != 1 or (order.size and (order.min() < 0 or order.max() >= x.shape[0])):
        raise SpottingError(
            f"online backprop: order must be a 1-D array of pattern indices in [0, {x.shape[0]}), "
            f"got shape {order.shape}"
        )
    _epoch(params, dw, x, t, order, int(n_hidden), float(alpha), float(beta))


def warm_up() -> None:
    """Compile (or load from the on-disk cache) the kernel now, e.g. before timing a training."""
    p = np.zeros(2 * 1 + 1 + 1 * 1 + 1)
    online_backprop_epoch(
        p,
        np.zeros_like(p),
        np.zeros((1, 2)),
        np.zeros((1, 1)),
        np.zeros(1, np.int64),
        n_hidden=1,
        alpha=0.1,
        beta=0.1,
    )
