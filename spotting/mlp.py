"""The paper's network (II.B, eqs. 1–9): 44 inputs, 44 sigmoid hidden units, one sigmoid output
per class.

All weights live in one flat float64 vector (``MLP.params``) with the layer matrices as views into
it, so trainers update one array in place and gradients come back in the same layout.

Forward pass (biases are weights on a constant input of 1, as in the paper's eqs.)::

    h = σ(x W1 + b1)        (hidden, 44 units)
    y = σ(h W2 + b2)        (one output per class)

Loss, eq. 1, summed over the outputs k of a pattern p and over the patterns::

    E = ½ Σ_p Σ_k (T_pk − y_pk)²

Gradient (the back-propagated deltas of eqs. 3–6, with σ'(a) = σ(a)(1 − σ(a)))::

    δ_out = (y − T) ⊙ y ⊙ (1 − y)          ∂E/∂W2 = hᵀ δ_out,  ∂E/∂b2 = Σ_p δ_out
    δ_hid = (δ_out W2ᵀ) ⊙ h ⊙ (1 − h)      ∂E/∂W1 = xᵀ δ_hid,  ∂E/∂b1 = Σ_p δ_hid
"""

from __future__ import annotations

import numpy as np

from spotting.errors import SpottingError
from spotting.features import N_FEATURES


def sigmoid(a: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Logistic function, numerically stable for any finite input: σ(a) = ½(1 + tanh(a/2)).

    ``tanh`` saturates cleanly, so there is no ``exp`` overflow (and no RuntimeWarning) for large
    |a|.
    """
    out = np.multiply(a, 0.5, out=out)
    np.tanh(out, out=out)
    out += 1.0
    out *= 0.5
    return out


class MLP:
    """A one-hidden-layer sigmoid network ``n_in``-``n_hidden``-``n_out``.

    Args:
        n_out: number of output units (classes).
        rng: the generator for the initial weights (required: no hidden global seed).
        n_in: inputs (44 for the paper's features).
        n_hidden: hidden units (44 in the paper).

    The initial weights are uniform in ±sqrt(6 / (fan_in + fan_out)) (Glorot), biases zero.
    """

    def __init__(
        self,
        n_out: int,
        rng: np.random.Generator | None,
        *,
        n_in: int = N_FEATURES,
        n_hidden: int = 44,
    ):
        for name, v in (("n_in", n_in), ("n_hidden", n_hidden), ("n_out", n_out)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise SpottingError(f"MLP: {name} must be a positive integer, got {v!r}")
        self.n_in, self.n_hidden, self.n_out = int(n_in), int(n_hidden), int(n_out)
        self.params = np.zeros(self.n_params, dtype=np.float64)
        self._bind()
        if rng is not None:
            if not isinstance(rng, np.random.Generator):
                raise SpottingError(
                    f"MLP: rng must be a numpy.random.Generator, got {type(rng).__name__}"
                )
            b1 = np.sqrt(6.0 / (self.n_in + self.n_hidden))
            b2 = np.sqrt(6.0 / (self.n_hidden + self.n_out))
            self.W1[...] = rng.uniform(-b1, b1, self.W1.shape)
            self.W2[...] = rng.uniform(-b2, b2, self.W2.shape)

    # ---------------------------------------------------------------------------------------------
    @property
    def n_params(self) -> int:
        return self.n_in * self.n_hidden + self.n_hidden + self.n_hidden * self.n_out + self.n_out

    def _bind(self) -> None:
        """Make W1, b1, W2, b2 views into ``params`` and preallocate the single-sample buffers."""
        i, h, k = self.n_in, self.n_hidden, self.n_out
        p = self.params
        o = 0
        self.W1 = p[o : o + i * h].reshape(i, h)
        o += i * h
        self.b1 = p[o : o + h]
        o += h
        self.W2 = p[o : o + h * k].reshape(h, k)
        o += h * k
        self.b2 = p[o : o + k]
        self._h1 = np.empty(h)
        self._y1 = np.empty(k)

    def weight_mask(self) -> np.ndarray:
        """1.0 for the entries of ``params`` that are weights (W1, W2), 0.0 for biases."""
        mask = np.zeros(self.n_params)
        i, h, k = self.n_in, self.n_hidden, self.n_out
        mask[: i * h] = 1.0
        mask[i * h + h : i * h + h + h * k] = 1.0
        return mask

    def set_params(self, params: np.ndarray) -> None:
        """Copy a flat parameter vector in (same layout as ``params``)."""
        params = np.asarray(params, dtype=np.float64)
        if params.shape != (self.n_params,):
            raise SpottingError(
                f"MLP.set_params: expected {self.n_params} values, got shape {params.shape}"
            )
        self.params[...] = params

    def copy(self) -> MLP:
        m = MLP(self.n_out, None, n_in=self.n_in, n_hidden=self.n_hidden)
        m.params[...] = self.params
        return m

    # ---------------------------------------------------------------------------------------------
    def hidden(self, x: np.ndarray) -> np.ndarray:
        """Hidden activations (M, n_hidden) for inputs ``x`` (M, n_in)."""
        return sigmoid(x @ self.W1 + self.b1)

    def forward(self, x: np.ndarray) -> np.ndarray:
        """Outputs (M, n_out) in (0, 1) for inputs (M, n_in); a (n_in,) input gives (n_out,)."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape[-1] != self.n_in:
            raise SpottingError(f"MLP: expected {self.n_in} inputs, got {x.shape[-1]}")
        return sigmoid(self.hidden(x) @ self.W2 + self.b2)

    def forward_one(self, x: np.ndarray) -> np.ndarray:
        """Outputs for one (n_in,) input into a preallocated buffer (overwritten by the next call).

        The hot path of :meth:`Spotter.push`: no allocation, no validation.
        """
        h = np.dot(x, self.W1, out=self._h1)
        h += self.b1
        sigmoid(h, out=h)
        y = np.dot(h, self.W2, out=self._y1)
        y += self.b2
        return sigmoid(y, out=y)

    def loss(self, x: np.ndarray, t: np.ndarray) -> float:
        """E = ½ Σ_p Σ_k (T_pk − y_pk)² (eq. 1), summed over the patterns."""
        d = np.asarray(t, dtype=np.float64) - self.forward(x)
        return 0.5 * float(np.sum(d * d))

    def loss_and_gradient(self, x: np.ndarray, t: np.ndarray) -> tuple[float, np.ndarray]:
        """E (eq. 1, summed over patterns) and ∂E/∂params as a flat vector in the ``params``
        layout."""
        x = np.asarray(x, dtype=np.float64)
        t = np.asarray(t, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self.n_in:
            raise SpottingError(f"MLP: expected inputs of shape (M, {self.n_in}), got {x.shape}")
        if t.shape != (x.shape[0], self.n_out):
            raise SpottingError(
                f"MLP: expected targets of shape ({x.shape[0]}, {self.n_out}), got {t.shape}"
            )
        h = self.hidden(x)
        y = sigmoid(h @ self.W2 + self.b2)
        err = y - t
        loss = 0.5 * float(np.sum(err * err))
        d_out = err * y * (1.0 - y)
        d_hid = (d_out @ self.W2.T) * h * (1.0 - h)
        grad = np.empty(self.n_params)
        i, hh, k = self.n_in, self.n_hidden, self.n_out
        o = 0
        np.matmul(x.T, d_hid, out=grad[o : o + i * hh].reshape(i, hh))
        o += i * hh
        grad[o : o + hh] = d_hid.sum(axis=0)
        o += hh
        np.matmul(h.T, d_out, out=grad[o : o + hh * k].reshape(hh, k))
        o += hh * k
        grad[o : o + k] = d_out.sum(axis=0)
        return loss, grad

    # ---------------------------------------------------------------------------------------------
    def to_arrays(self, prefix: str) -> dict[str, np.ndarray]:
        """The weights as named arrays for an ``.npz`` (exact float64 round trip)."""
        return {
            f"{prefix}_W1": self.W1.copy(),
            f"{prefix}_b1": self.b1.copy(),
            f"{prefix}_W2": self.W2.copy(),
            f"{prefix}_b2": self.b2.copy(),
        }

    @classmethod
    def from_arrays(
        cls, arrays: dict[str, np.ndarray], prefix: str, *, where: str = "model"
    ) -> MLP:
        """Inverse of :meth:`to_arrays`; checks the shapes agree."""
        try:
            W1, b1, W2, b2 = (
                np.asarray(arrays[f"{prefix}_{n}"], dtype=np.float64)
                for n in ("W1", "b1", "W2", "b2")
            )
        except KeyError as exc:
            raise SpottingError(f"{where}: missing array {exc.args[0]!r}") from None
        if (
            W1.ndim != 2
            or W2.ndim != 2
            or b1.shape != (W1.shape[1],)
            or W2.shape[0] != W1.shape[1]
            or b2.shape != (W2.shape[1],)
        ):
            raise SpottingError(
                f"{where}: inconsistent {prefix} weight shapes W1 {W1.shape}, b1 {b1.shape}, "
                f"W2 {W2.shape}, b2 {b2.shape}"
            )
        m = cls(W2.shape[1], None, n_in=W1.shape[0], n_hidden=W1.shape[1])
        m.W1[...] = W1
        m.b1[...] = b1
        m.W2[...] = W2
        m.b2[...] = b2
        return m
