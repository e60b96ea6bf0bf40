"""k-means clustering in numpy (k-means++ seeding, Lloyd iterations, best of a few restarts)."""

from __future__ import annotations

import numpy as np

from spotting.errors import SpottingError


def _sq_dist(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    d = (x * x).sum(1)[:, None] - 2.0 * x @ c.T + (c * c).sum(1)[None, :]
    return np.maximum(d, 0.0)


def kmeans(
    x: np.ndarray, k: int, rng: np.random.Generator, *, n_init: int = 3, max_iter: int = 100
) -> tuple[np.ndarray, np.ndarray]:
    """Cluster the rows of ``x`` (M, F) into at most ``k`` groups.

    Returns:
        ``(centers (k', F), labels (M,))`` with ``k' = min(k, number of distinct rows)``; labels are
        0..k'−1, every cluster non-empty, ordered by decreasing size (ties by first member).
    """
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] == 0:
        raise SpottingError(f"kmeans: expected a non-empty (M, F) array, got shape {x.shape}")
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise SpottingError(f"kmeans: k must be a positive integer, got {k!r}")
    k = int(min(k, np.unique(x, axis=0).shape[0]))
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for _ in range(max(1, n_init)):
        centers = _plus_plus(x, k, rng)
        labels = np.zeros(x.shape[0], dtype=np.int64)
        for it in range(max_iter):
            d = _sq_dist(x, centers)
            new = d.argmin(1)
            if it and np.array_equal(new, labels):
                break
            labels = new
            for j in range(k):
                members = x[labels == j]
                if members.shape[0]:
                    centers[j] = members.mean(0)
                else:  # an emptied cluster restarts at the point farthest from its centre
                    far = int(d[np.arange(x.shape[0]), labels].argmax())
                    centers[j] = x[far]
                    labels[far] = j
        inertia = float(_sq_dist(x, centers)[np.arange(x.shape[0]), labels].sum())
        if best is None or inertia < best[0]:
            best = (inertia, centers.copy(), labels.copy())
    assert best is not None
    _, centers, labels = best
    used = [j for j in range(k) if np.any(labels == j)]
    sizes = [(-int(np.sum(labels == j)), int(np.flatnonzero(labels == j)[0]), j) for j in used]
    order = [j for _, _, j in sorted(sizes)]
    remap = np.full(k, -1, dtype=np.int64)
    remap[order] = np.arange(len(order))
    return centers[order], remap[labels]


def _plus_plus(x: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    m = x.shape[0]
    centers = np.empty((k, x.shape[1]))
    centers[0] = x[rng.integers(m)]
    d = _sq_dist(x, centers[:1])[:, 0]
    for j in range(1, k):
        total = d.sum()
        i = int(rng.choice(m, p=d / total)) if total > 0 else int(rng.integers(m))
        centers[j] = x[i]
        d = np.minimum(d, _sq_dist(x, centers[j : j + 1])[:, 0])
    return centers
