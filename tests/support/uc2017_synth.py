"""A small synthetic UC2017-like CSV: 24 well-separated classes, users whose sensors differ by an
offset and a gain (as real users' counts per degree do)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from glove.datasets.uc2017 import HEADER


def write_csv(
    path: Path, users=(1, 2, 3), per_class: int = 4, seed: int = 0, user_shift: float = 25.0
) -> Path:
    rng = np.random.default_rng(seed)
    centres = rng.uniform(60, 190, (24, 22))
    lines = [",".join(HEADER)]
    for u in users:
        gain = rng.uniform(0.8, 1.2, 22)
        shift = rng.uniform(-user_shift, user_shift, 22)
        for g in range(1, 25):
            for _ in range(per_class):
                x = 128 + gain * (centres[g - 1] - 128) + shift + rng.normal(0, 3, 22)
                raw = np.clip(np.round(x), 1, 255).astype(int)
                lines.append(",".join([str(u), str(g), *map(str, raw)]))
    path.write_text("\n".join(lines) + "\n")
    return path
