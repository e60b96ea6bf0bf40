"""Tests of spotting/experiments/ray_backend.py: Ray tasks give the process pool's tables and
UC2017 LOUO figures."""

from __future__ import annotations

import importlib.util
import json

import pytest

from spotting.errors import SpottingError
from spotting.experiments import ExperimentSettings, format_table_iii, run_experiments

HAVE_RAY = importlib.util.find_spec("ray") is not None


@pytest.mark.slow  # ~33 s here: two reproductions and a Ray start
@pytest.mark.skipif(
    not HAVE_RAY, reason="Ray is not installed (pip install 'glove-teleop[cluster]')"
)
def test_ray_backend_on_a_local_2_cpu_instance_gives_the_process_pools_tables():
    settings = ExperimentSettings(reps=1, users=2, train_reps=2, seed=4)
    kw = {"configs": ["paper", "ours"]}
    pooled = run_experiments([1], settings, jobs=2, **kw)
    on_ray = run_experiments([1], settings, jobs=2, backend="ray", **kw)
    assert format_table_iii(on_ray) == format_table_iii(pooled)
    for c in ("paper", "ours"):
        a, b = pooled[1].results[c], on_ray[1].results[c]
        # compared as JSON text: a deletion's latency is NaN, and NaN != NaN in a dict comparison
        assert _same(a.metrics.to_dict(), b.metrics.to_dict())
        assert _same(
            {u: m.to_dict() for u, m in a.per_user.items()},
            {u: m.to_dict() for u, m in b.per_user.items()},
        )


@pytest.mark.slow  # a Ray start and two small LOUO runs
def test_ray_backend_gives_the_process_pools_uc2017_louo(tmp_path):
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'glove-teleop[cluster]')")
    from glove.datasets.uc2017 import load_uc2017
    from spotting.experiments.uc2017_louo import LouoSettings, evaluate_louo
    from tests.support import uc2017_synth

    data = load_uc2017(uc2017_synth.write_csv(tmp_path / "sg24.csv"))
    quick = LouoSettings(paper_epochs=1500, ours_epochs=80, ensemble=1)
    pooled = evaluate_louo(data, quick, jobs=2)
    on_ray = evaluate_louo(data, quick, jobs=2, backend="ray")
    assert on_ray["louo"] == pooled["louo"]
    assert on_ray["details"]["open_set_per_user"] == pooled["details"]["open_set_per_user"]


def _same(a: object, b: object) -> bool:
    return json.dumps(a, sort_keys=True, default=str) == json.dumps(b, sort_keys=True, default=str)


def test_unknown_backend_is_refused():
    with pytest.raises(SpottingError, match="backend must be one of \\('process', 'ray'\\)"):
        run_experiments([1], ExperimentSettings(users=1), backend="dask")
