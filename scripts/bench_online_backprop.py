#!/usr/bin/env python3
"""Timings of the paper's per-pattern backprop: NumPy reference vs the numba kernel, as JSON.

``PYTHONPATH=$PWD python scripts/bench_online_backprop.py [--epochs 10000] [--json PATH]``

Data: net 1 of Test 4 (44-44-30) for simulated user 0 of seed 0, exactly the patterns
``train_spotter`` builds with the ``paper`` configuration (captured from its net-1 trainer call).
Reports the kernel's cold (empty numba cache) and warm compile/load time, ms per epoch of both
implementations (median of 3; wall clock and this process's CPU time, since a shared machine
inflates the first), and ``--epochs`` online epochs against the same number of batch
epochs (the other reading of "10 000 iterations"): seconds and final mean loss E/N.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from spotting.experiments import runner
from spotting.mlp import MLP
from spotting.training import pipeline
from spotting.training.trainers import BackpropMomentum

_COMPILE = (
    "import time; t0 = time.perf_counter(); "
    "from spotting.training.online_backprop import warm_up; warm_up(); "
    "print(time.perf_counter() - t0)"
)


class _Captured(Exception):
    pass


class _Capture(BackpropMomentum):
    """A trainer that keeps net 1's data, start weights and rng, then stops train_spotter."""

    got: tuple = ()

    def _fit(self, mlp, x, t, rng):
        _Capture.got = (mlp.copy(), x.copy(), t.copy(), rng)
        raise _Captured


def net1_problem(seed: int = 0) -> tuple[MLP, np.ndarray, np.ndarray, np.random.Generator]:
    spec = runner.TESTS[4]
    ud = runner.make_user_data("test4", runner.ExperimentSettings(users=1, reps=1, seed=seed))[0]
    cfg = runner.spotter_config(spec, "paper", seed=runner._seed(seed, 4, 0, 3))
    real = pipeline.make_trainer
    pipeline.make_trainer = lambda config, progress=None: _Capture()  # type: ignore[assignment]
    try:
        pipeline.train_spotter([ud.train], cfg, gestures=runner.gestures_of("test4"))
    except _Captured:
        pass
    finally:
        pipeline.make_trainer = real  # type: ignore[assignment]
    return _Capture.got


def compile_seconds(cache_dir: str) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run(
        [sys.executable, "-c", _COMPILE], env=env, capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip())


def ms_per_epoch(net, x, t, epochs: int, reference: bool) -> dict[str, float]:
    """Median of 3 runs of ``epochs`` epochs: wall-clock and CPU (this process) ms per epoch."""
    wall, cpu = [], []
    for r in range(3):
        tr = BackpropMomentum(epochs=epochs, mode="online", reference=reference)
        c0 = time.process_time()
        wall.append(tr.fit(net.copy(), x, t, np.random.default_rng(r)).seconds / epochs * 1e3)
        cpu.append((time.process_time() - c0) / epochs * 1e3)
    return {"wall": float(np.median(wall)), "cpu": float(np.median(cpu))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--epochs", type=int, default=10_000)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    out: dict = {}
    with tempfile.TemporaryDirectory() as d:
        out["compile_cold_s"] = compile_seconds(d)
        out["compile_warm_s"] = float(np.median([compile_seconds(d) for _ in range(3)]))
    net, x, t, rng = net1_problem()
    out["shape"] = [net.n_in, net.n_hidden, net.n_out]
    out["n_patterns"] = int(x.shape[0])
    from spotting.training.online_backprop import warm_up

    warm_up()
    out["numpy_ms_per_epoch"] = ms_per_epoch(net, x, t, 5, True)
    out["numba_ms_per_epoch"] = ms_per_epoch(net, x, t, 50, False)
    print(json.dumps(out), flush=True)
    for mode in ("online", "batch"):
        t0, c0 = time.perf_counter(), time.process_time()
        rep = BackpropMomentum(epochs=a.epochs, mode=mode).fit(net.copy(), x, t, rng)
        out[mode] = {
            "epochs": rep.epochs,
            "seconds": time.perf_counter() - t0,
            "cpu_seconds": time.process_time() - c0,
            "final_mean_loss": rep.final_loss,
        }
        print(json.dumps({mode: out[mode]}), flush=True)
    out["load_average_1min"] = os.getloadavg()[0]  # the machine is shared: wall time inflates
    text = json.dumps(out, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
