"""Run the demo over seeds x users and print the table of docs/demo.md.

    .venv/bin/python scripts/demo_campaign.py [--seeds 1-10] [--users 1,2,3] [--task pick-place]
        [--out runs/] [--json campaign.json]

Each run is a fresh ``glove-teleop demo --out OUT/u<user>-s<seed>`` in its own process (so it
trains its own spotter); its summary.json and the process's peak RSS and wall time are collected.
Runs one after the other: the figures are those of one run on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path


def _ids(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(x) for x in text.split(",")]


def run_one(task: str, user: int, seed: int, out: Path) -> dict:
    cmd = [sys.executable, "-m", "teleop.cli", "demo", "--task", task, "--user", str(user)]
    cmd += ["--seed", str(seed), "--out", str(out), "--quiet"]
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # a child per run, so that its peak RSS is its own
        os.execv(sys.executable, cmd)
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    summary = (
        json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    )
    return {
        "user": user,
        "seed": seed,
        "exit": os.waitstatus_to_exitcode(status),
        "success": bool(summary.get("task_success")),
        "placement_error_mm": (
            None if summary.get("placement_error_m") is None else 1e3 * summary["placement_error_m"]
        ),
        "insertions": summary.get("insertions"),
        "deletions": summary.get("deletions"),
        "substitutions": summary.get("substitutions"),
        "corrections": summary.get("corrections"),
        "gave_up": summary.get("gave_up"),
        "wall_s": wall,
        "peak_rss_mb": usage.ru_maxrss / 1024,  # Linux: kB
        "cpu_s": usage.ru_utime + usage.ru_stime,
    }


def table(runs: list[dict]) -> str:
    head = (
        "| user | successes | placement error median / max [mm] | insertions | deletions | "
        "substitutions | corrections | wall max [s] | CPU max [s] | peak RSS max [MB] |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
    )
    rows = []
    for user in sorted({r["user"] for r in runs}):
        rs = [r for r in runs if r["user"] == user]
        errs = [r["placement_error_mm"] for r in rs if r["placement_error_mm"] is not None]
        rows.append(
            f"| {user} | {sum(r['success'] for r in rs)}/{len(rs)} | "
            + (f"{statistics.median(errs):.1f} / {max(errs):.1f}" if errs else "–")
            + f" | {sum(r['insertions'] or 0 for r in rs)} | {sum(r['deletions'] or 0 for r in rs)}"
            f" | {sum(r['substitutions'] or 0 for r in rs)}"
            f" | {sum(r['corrections'] or 0 for r in rs)}"
            f" | {max(r['wall_s'] for r in rs):.1f} | {max(r['cpu_s'] for r in rs):.1f}"
            f" | {max(r['peak_rss_mb'] for r in rs):.0f} |"
        )
    return head + "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("--seeds", type=_ids, default=_ids("1-10"))
    p.add_argument("--users", type=_ids, default=_ids("1,2,3"))
    p.add_argument("--task", default="pick-place")
    p.add_argument("--out", type=Path, default=Path("runs"))
    p.add_argument("--json", type=Path)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    runs = []
    for user in args.users:
        for seed in args.seeds:
            r = run_one(args.task, user, seed, args.out / f"u{user}-s{seed}")
            runs.append(r)
            err = r["placement_error_mm"]
            print(
                f"user {user} seed {seed}: {'ok  ' if r['success'] else 'FAIL'} "
                f"{'–' if err is None else f'{err:.1f} mm'}, ins {r['insertions']}, "
                f"del {r['deletions']}, corr {r['corrections']}, {r['wall_s']:.1f} s wall, "
                f"{r['cpu_s']:.1f} s CPU, {r['peak_rss_mb']:.0f} MB"
                + (f" ({r['gave_up']})" if r["gave_up"] else ""),
                file=sys.stderr,
                flush=True,
            )
    print(table(runs))
    if args.json is not None:
        args.json.write_text(json.dumps({"task": args.task, "runs": runs}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
