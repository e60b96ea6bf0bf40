"""The batch spotting path: a whole recording through :class:`~spotting.spotter.Spotter` at once.

:meth:`Spotter.run` calls :func:`run_batch`. It gives the same decisions as pushing the samples one
by one (``Spotter.push``), computed in three vectorised steps:

1. **Features and nets as matrix products**, over chunks of :data:`CHUNK` rows: the scaled
   features ``[x(t), x(t−n)]``, net 1 on every row, net 2 only on the rows net 1 accepts.
2. **Fragile rows again, one by one**: a matrix–matrix product may differ from the push path's
   matrix–vector product in the last bit (~1e-16), so a row whose decision hinges on a comparison
   closer than :data:`FRAGILE` (net 1's best output against the accept threshold, or against its
   runner-up when it is accepted; net 2's best against the reject threshold) is recomputed with
   the push path's own ``MLP.forward_one``. The decisions are then identical to ``push``; the
   stored outputs agree with it to ~1e-15.
3. **The minimum-active filter by run-length logic** (:func:`min_active_runs`): one step per run of
   equal per-sample decisions instead of one per sample.

The result is a :class:`~spotting.spot_arrays.SpotArrays` (arrays, not one object per sample).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from glove.io.recording import Recording
from spotting.blas_threads import blas_threads
from spotting.spot_arrays import (
    NONE,
    REJECT_FILTER,
    REJECT_MOTION,
    REJECT_NET1,
    REJECT_NET2,
    REJECT_OK,
    SpotArrays,
)
from spotting.stillness import still_mask

if TYPE_CHECKING:
    from spotting.mlp import MLP
    from spotting.spotter import Spotter

CHUNK = 4096
"""Rows per matrix product: large enough to amortise the call, small enough to stay in cache."""

FRAGILE = 1e-9
"""A decision whose deciding comparison is closer than this is recomputed as ``push`` does.

Matrix–matrix and matrix–vector products differ by a few 1e-16 on these nets' outputs in (0, 1);
1e-9 leaves six orders of magnitude of headroom and still re-checks almost no rows.
"""


def _halved(net: MLP) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The net's weights times ½: σ(a) = ½(1 + tanh(a/2)) and halving is exact in binary."""
    return 0.5 * net.W1, 0.5 * net.b1, 0.5 * net.W2, 0.5 * net.b2


def _forward(halved: tuple[np.ndarray, ...], z: np.ndarray) -> np.ndarray:
    """``net.forward`` on prepared weights (:func:`_halved`), one pass less per layer."""
    w1, b1, w2, b2 = halved
    h = z @ w1
    h += b1
    np.tanh(h, out=h)
    h += 1.0
    h *= 0.5
    y = h @ w2
    y += b2
    np.tanh(y, out=y)
    y += 1.0
    y *= 0.5
    return y


def min_active_runs(decision: np.ndarray, k_on: int, m_off: int) -> np.ndarray:
    """What :class:`~spotting.min_active.MinActiveFilter` reports, from reset, for a whole stream.

    Args:
        decision: (N,) per-sample decisions as class indices, :data:`NONE` (-1) for nothing.
        k_on: consecutive samples a gesture must be decided before it is reported.
        m_off: consecutive samples without it before a reported gesture is released.

    Returns:
        (N,) reported class indices (:data:`NONE` for nothing), equal to ``MinActiveFilter.update``
        applied sample by sample.
    """
    d = np.asarray(decision, dtype=np.int64)
    n = d.size
    if k_on == 1 and m_off == 1 or n == 0:
        return d.copy()
    out = np.empty(n, dtype=np.int64)
    starts = np.flatnonzero(np.concatenate(([True], d[1:] != d[:-1])))
    ends = np.append(starts[1:], n)
    reported, miss = NONE, 0
    # One step per run of equal decisions; within a run the filter's state changes at most twice
    # (a release of the old gesture, then the switch to the run's label at its k_on-th sample).
    for s, e, label in zip(starts.tolist(), ends.tolist(), d[starts].tolist(), strict=True):
        length = e - s
        if label == reported:  # a reported gesture decided again: nothing changes
            out[s:e] = reported
            miss = 0
            continue
        switch = k_on - 1 if label != NONE and length >= k_on else length  # offset of the switch
        pos = s
        if reported != NONE:
            release = m_off - miss - 1  # offset at which the miss count reaches m_off
            if release < switch:
                out[s : s + release] = reported
                pos = s + release
                reported, miss = NONE, 0
            else:
                miss += switch
        out[pos : s + switch] = reported
        if switch < length:
            out[s + switch : e] = label
            reported, miss = label, 0
    return out


def run_batch(
    spotter: Spotter,
    recording: Recording,
    *,
    outputs: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> SpotArrays:
    """The decisions of ``spotter`` for every sample of ``recording``, from a reset (see the module
    docstring), on one BLAS thread (44-wide products: more threads only contend).

    Args:
        spotter: the trained spotter (its online state is not touched).
        recording: the stream.
        outputs: keep both nets' outputs per sample (``False`` saves (N, K1 + K2) floats when only
            the decisions are wanted, as in scoring).
        progress: optional ``progress(done, total)``, called after every chunk.
    """
    with blas_threads(1):
        return _run_batch(spotter, recording, outputs=outputs, progress=progress)


def _run_batch(
    spotter: Spotter,
    recording: Recording,
    *,
    outputs: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> SpotArrays:
    t = np.asarray(recording.t, dtype=np.float64)
    angles = np.asarray(recording.angles, dtype=np.float64)
    n = t.size
    n_lag = spotter.config.n_lag
    net1, net2 = spotter.net1, spotter.net2
    k1 = net1.n_out
    k2 = 0 if net2 is None else net2.n_out
    acc, rej = float(spotter.config.accept_threshold), float(spotter.config.reject_threshold)
    offset, gain = np.asarray(spotter.scaler.offset), np.asarray(spotter.scaler.gain)
    half1 = _halved(net1)
    half2 = None if net2 is None else _halved(net2)

    candidate = np.full(n, NONE, dtype=np.int64)
    decided = np.full(n, NONE, dtype=np.int64)
    stage = np.full(n, REJECT_NET1, dtype=np.int8)
    y1_all = np.zeros((n, k1)) if outputs else None
    y2_all = np.full((n, k2), np.nan) if outputs and net2 is not None else None
    net2_used = np.zeros(n, dtype=bool)
    cfg = spotter.config
    # the stillness gate of push, for the whole stream from a reset (identical decisions)
    still = (
        still_mask(t, angles, cfg.stillness_window, cfg.stillness_deg_s)
        if cfg.stillness_window
        else None
    )

    for lo in range(n_lag, n, CHUNK):
        hi = min(n, lo + CHUNK)
        z = np.concatenate([angles[lo:hi], angles[lo - n_lag : hi - n_lag]], axis=1)
        z -= offset
        z *= gain
        y1 = _forward(half1, z)
        rows = np.arange(hi - lo)
        best = y1.argmax(axis=1)
        top = y1[rows, best]
        fragile = np.abs(top - acc) < FRAGILE
        if k1 > 1:  # which class wins matters only when it is accepted
            up = np.flatnonzero(top >= acc)
            part = np.partition(y1[up], k1 - 2, axis=1)
            fragile[up[(part[:, k1 - 1] - part[:, k1 - 2]) < FRAGILE]] = True
        for i in np.flatnonzero(fragile).tolist():  # as push computes them, bit for bit
            y1[i] = net1.forward_one(z[i])
            best[i] = int(y1[i].argmax())
            top[i] = y1[i, best[i]]
        ok = top >= acc
        cand = np.where(ok, best, NONE)
        dec = cand.copy()
        st = np.where(ok, REJECT_OK, REJECT_NET1).astype(np.int8)
        if still is not None:  # accepted while the hand moves: nothing, and net 2 is not asked
            moving = ok & ~still[lo:hi]
            dec[moving] = NONE
            st[moving] = REJECT_MOTION
            ok = ok & still[lo:hi]
        if net2 is not None and half2 is not None:
            acc_rows = np.flatnonzero(ok)
            if acc_rows.size:
                y2 = _forward(half2, z[acc_rows])
                top2 = y2.max(axis=1)
                for j in np.flatnonzero(np.abs(top2 - rej) < FRAGILE).tolist():
                    y2[j] = net2.forward_one(z[acc_rows[j]])
                    top2[j] = y2[j].max()
                no = acc_rows[top2 >= rej]
                dec[no] = NONE
                st[no] = REJECT_NET2
                net2_used[lo + acc_rows] = True
                if y2_all is not None:
                    y2_all[lo + acc_rows] = y2
        candidate[lo:hi], decided[lo:hi], stage[lo:hi] = cand, dec, st
        if y1_all is not None:
            y1_all[lo:hi] = y1
        if progress is not None:
            progress(hi, n)
    if progress is not None and n <= n_lag:
        progress(n, n)

    gesture = min_active_runs(decided, spotter.config.min_active_k, spotter.config.release_m)
    stage[(decided != NONE) & (gesture != decided)] = REJECT_FILTER
    previous = np.concatenate(([NONE], gesture[:-1]))
    fresh = (gesture != NONE) & (gesture != previous)
    return SpotArrays(
        t=t.copy(),
        gesture=gesture.astype(np.int16),
        fresh=fresh,
        candidate=candidate.astype(np.int16),
        rejected=stage,
        net2_used=net2_used,
        net1=y1_all,
        net2=y2_all,
        gesture_classes=spotter.gesture_classes,
    )
