import json

import pytest

from teleop import bench
from teleop.bench import BenchResult, Better
from teleop.cli.main import main
from teleop.errors import TeleopError


def test_a_result_passes_on_the_side_its_target_names():
    assert BenchResult("a", "s", 1.0, (1.0,), 2.0, Better.LOWER, "").passed is True
    assert BenchResult("a", "s", 3.0, (3.0,), 2.0, Better.LOWER, "").passed is False
    assert BenchResult("a", "x", 3.0, (3.0,), 2.0, Better.HIGHER, "").passed is True
    assert BenchResult("a", "x", 3.0, (3.0,), None, Better.HIGHER, "").passed is None


def test_better_is_an_enum_and_the_json_keeps_its_value():
    r = BenchResult("a", "s", 1.0, (1.0,), 2.0, Better.LOWER, "")
    assert r.to_dict()["better"] == "lower" and r.to_dict()["passed"] is True
    with pytest.raises(TeleopError, match="better must be a Better, got 'lower'"):
        BenchResult("a", "s", 1.0, (1.0,), 2.0, "lower", "")


def test_parser_case_really_parses_ten_thousand_records():
    r = bench.bench_parser(1)
    assert r.unit == "records/s" and r.median > 0 and len(r.values) == 1


@pytest.fixture
def fake_results(monkeypatch):
    results = [
        BenchResult("fast thing", "us", 5.0, (4.0, 5.0, 6.0), 10.0, Better.LOWER, "n"),
        BenchResult("slow thing", "s", 50.0, (50.0,), 10.0, Better.LOWER, "n"),
    ]
    monkeypatch.setattr(bench, "run_bench", lambda quick=False, progress=None: results)
    return results


def test_cli_writes_every_figure_and_exits_1_when_a_target_is_missed(
    fake_results, tmp_path, capsys
):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 1
    doc = json.loads(out.read_text())
    assert doc["quick"] is True
    assert [(r["name"], r["median"], r["passed"]) for r in doc["results"]] == [
        ("fast thing", 5.0, True),
        ("slow thing", 50.0, False),
    ]
    printed = capsys.readouterr().out
    assert "MISSED" in printed and "slow thing" in printed
