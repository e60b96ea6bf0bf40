"""``glove-teleop bench``: the performance figures with their targets.

``scripts/bench.py`` runs this same subcommand.
"""

from __future__ import annotations

from teleop.cli.common import Progress, add_common, write_json

HELP = "measure the performance figures (medians, targets) and write them as JSON"
DESCRIPTION = (
    "Measure every stage's performance figure: serial parsing, glove simulation, Spotter.push, "
    "training (backprop vs iRprop+), the control tick, jogging real-time factor, Rerun logging and "
    "(without --quick) the full reproduction of Tests 1-4. Prints a table; --json writes the "
    "figures. Exit 1 when a target is missed."
)


def add_arguments(parser) -> None:
    parser.add_argument(
        "--quick", action="store_true", help="fewer repetitions; skip the full reproduction"
    )
    add_common(parser, json_out=True)


def run(args) -> int:
    from teleop.bench import REPRODUCE_CASE, run_bench
    from teleop.bench_goals import measure_goals, missed

    prog = Progress("bench", quiet=args.quiet)
    results = run_bench(quick=args.quick, progress=lambda name: prog.update(0, name))
    rep = [r.median for r in results if r.name == REPRODUCE_CASE]
    goals = measure_goals(
        args.quick,
        progress=lambda name: prog.update(0, name),
        reproduce_s=rep[0] if rep else None,
    )
    prog.done()
    width = max(len(r.name) for r in results)
    for r in results:
        target = "" if r.target is None else f"{r.better.symbol} {r.target:g}"
        verdict = {True: "ok", False: "MISSED", None: ""}[r.passed]
        print(f"{r.name:<{width}}  {r.median:12.4g} {r.unit:<9} {target:<12} {verdict}")
    _print_goals(goals)
    bad = missed(goals)
    if bad:
        print(f"missed goals: {', '.join(bad)}")
    if args.json:
        write_json(
            args.json,
            {"quick": bool(args.quick), **goals, "results": [r.to_dict() for r in results]},
        )
    return 1 if bad or any(r.passed is False for r in results) else 0


def _print_goals(goals: dict, prefix: str = "") -> None:
    for key, node in goals.items():
        name = f"{prefix}.{key}" if prefix else key
        if key == "machine" or not isinstance(node, dict):
            continue
        if "value" in node and "passed" in node:
            v = "-" if node["value"] is None else format(node["value"], ".4g")
            t = "" if node["target"] is None else ("<= " if node["better"] == "lower" else ">= ")
            t += "" if node["target"] is None else format(node["target"], "g")
            verdict = {True: "ok", False: "MISSED", None: ""}[node["passed"]]
            print(f"{name:<40} {v:>12} {t:<12} {verdict}")
        else:
            _print_goals(node, name)
