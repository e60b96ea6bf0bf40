"""``glove-teleop simulate``: write a labelled recording from the simulated glove.

``--stats`` prints the simulator's spreads beside the real UC2017 ones.
"""

from __future__ import annotations

from pathlib import Path

from glove.validation import loads_json, read_regular_file
from teleop.cli.common import Progress, UsageError, add_common, add_seed, npz_out, write_json

HELP = "write a labelled glove recording from the simulated glove"
DESCRIPTION = (
    "Simulate synthetic users performing a script (the paper's test sequence, training "
    "demonstrations, Test 4's 30 gestures, random sequences) and write a recording with its ground "
    "truth (class held, phase, user): .npz, or the CSV export when --out ends in .csv (another "
    "suffix is refused). User N is the same person for the same --seed and --config, whichever "
    "other users are chosen. --handshapes FILE makes them perform another hand-shape library "
    "(its gestures are the recording's classes; scripts training-all, sequence and random-all show "
    "every gesture of it). --stats prints the fitted-versus-real spread table (needs the UC2017 "
    "CSV)."
)


def _user_ids(text: str) -> list[int]:
    try:
        ids = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(
            f"--users {text!r}: expected comma-separated user ids, e.g. 1,2,3"
        ) from None
    if not ids or any(i < 1 for i in ids):
        raise UsageError(f"--users {text!r}: expected user ids >= 1, e.g. 1,2,3")
    if len(set(ids)) != len(ids):
        raise UsageError(f"--users {text!r}: a user id is repeated")
    return ids


def add_arguments(parser) -> None:
    from glove.constants import SCRIPT_NAMES

    parser.add_argument(
        "--out",
        type=Path,
        metavar="FILE",
        help="recording to write: .npz, or .csv (the CSV export: glove.io.csv_io); "
        "required unless only --stats",
    )
    parser.add_argument(
        "--users", default="1", metavar="IDS", help="comma-separated user ids (default: 1)"
    )
    parser.add_argument(
        "--script",
        default="paper-test",
        metavar="NAME",
        help=f"one of {', '.join(SCRIPT_NAMES)} (default: paper-test; the paper's need the "
        "shipped library's G1-G10, the last three take every gesture of --handshapes)",
    )
    parser.add_argument(
        "--handshapes",
        type=Path,
        metavar="JSON",
        help="the hand-shape library the users perform (default: the shipped one, G1-G30)",
    )
    parser.add_argument(
        "--reps",
        type=int,
        default=None,
        metavar="N",
        help="repetitions (default: the script's own, see glove.sim.scripts.script_by_name)",
    )
    add_seed(parser, 0, "random seed (default: 0)")
    parser.add_argument(
        "--config",
        metavar="JSON",
        help="SimConfig fields to override: a JSON file or an inline JSON object",
    )
    parser.add_argument(
        "--stats", action="store_true", help="print simulated vs real (UC2017) spreads per channel"
    )
    parser.add_argument(
        "--data",
        type=Path,
        default=None,
        metavar="CSV",
        help="UC2017 CSV for --stats (default: users 1-6, shipped with the package)",
    )
    add_common(parser, json_out=True)


MAX_CONFIG_BYTES = 2**20
"""The largest ``--config`` file read (a full config is some 3 kB)."""


def _config(text: str | None):
    from glove.sim.simulated import SimConfig

    if text is None:
        return SimConfig()
    if text.lstrip().startswith("{"):
        src: str | bytes = text
        where = "--config"
    else:
        path = Path(text)
        if not path.exists():
            raise UsageError(
                f"--config {text}: no such file (give a JSON file or an inline JSON object)"
            )
        where = f"--config {path}"
        src = read_regular_file(path, where, UsageError, max_bytes=MAX_CONFIG_BYTES)
    # non-UTF-8 text, deep nesting, huge integers, NaN and lone surrogates: one UsageError
    d = loads_json(src, where, UsageError)
    return SimConfig.from_dict(d, where=where)


def run(args) -> int:
    import numpy as np

    from glove.sim.handshapes import load_library
    from glove.sim.scripts import script_by_name
    from glove.sim.simulated import population, simulate

    if args.out is None and not args.stats:
        raise UsageError("give --out FILE (and/or --stats)")
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: expected a whole number >= 0")
    if args.reps is not None and args.reps < 1:
        raise UsageError(f"--reps {args.reps}: expected a whole number >= 1")
    if args.stats and args.handshapes is not None:
        raise UsageError(
            "--stats compares the shipped library's users with UC2017: drop --handshapes"
        )
    out = None if args.out is None else npz_out(args.out, what="recording", csv=True)
    config = _config(args.config)
    ids = _user_ids(args.users)
    summary: dict = {}
    if out is not None:
        library = load_library(args.handshapes)
        rng = np.random.default_rng(args.seed)
        script = script_by_name(args.script, args.reps, rng, library=library)
        users = population(ids, seed=args.seed, config=config, library=library)
        progress = Progress("simulate", len(users), unit="users", quiet=args.quiet)
        rec = simulate(users, script, args.seed, config)
        progress.update(len(users))
        if out.suffix.lower() == ".csv":
            from glove.io.csv_io import save_csv

            path = save_csv(rec, out)
        else:
            path = rec.save(out)
        progress.done()
        summary.update(
            {
                "out": str(path),
                "samples": len(rec),
                "duration_s": rec.duration_s,
                "users": ids,
                "script": script.name,
                "steps_per_user": len(script),
                "seed": args.seed,
                "demonstration_time_s": rec.meta["demonstration_time_s"],
                "handshapes": library.describe(),
            }
        )
        print(
            f"wrote {path}: {len(rec)} samples, {rec.duration_s:.1f} s, "
            f"users {','.join(map(str, ids))}, "
            f"script {script.name} ({len(script)} steps per user), seed {args.seed}"
        )
    if args.stats:
        from glove.sim.spreads import format_table, ratios, real_spreads, simulated_spreads

        real = real_spreads(args.data)
        sim = simulated_spreads(config, seed=args.seed)
        print(format_table(real, sim))
        w, b = ratios(real, sim)
        summary["stats"] = {
            "within_ratio": w.tolist(),
            "between_ratio": b.tolist(),
            "real_within_deg": real.within_deg.tolist(),
            "sim_within_deg": sim.within_deg.tolist(),
            "real_between_deg": real.between_deg.tolist(),
            "sim_between_deg": sim.between_deg.tolist(),
            "real_range_deg": real.range_deg.tolist(),
            "sim_range_deg": sim.range_deg.tolist(),
            "robust_ratio": {"real": real.robust_ratio, "sim": sim.robust_ratio},
            "kurtosis": {"real": real.kurtosis, "sim": sim.kurtosis},
            "louo_nearest_mean_accuracy": {"real": real.louo_accuracy, "sim": sim.louo_accuracy},
        }
    if args.json is not None:
        write_json(args.json, summary)
    return 0
