"""``glove-teleop demo``: a simulated operator picks and places a box by gestures, one command."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from teleop.cli import common, export, live
from teleop.cli.common import TaskFailed, UsageError

if TYPE_CHECKING:  # pragma: no cover
    from glove.sim.synthetic_user import SyntheticUser
    from spotting.spotter import Spotter
    from teleop.commands.command_map import CommandMap
    from teleop.operator.tasks import Task
    from teleop.recording.sinks import ViewerTarget

HELP = "the embedded demo: a simulated operator picks and places a box by gestures"
DESCRIPTION = (
    "Trains the spotter of synthetic user --user on simulated demonstrations (the 'ours' "
    "configuration; cached in DIR/spotter.npz, so a second run skips training), then a simulated "
    "operator performs --task by gestures through the whole pipeline (glove, spotter, Table I, "
    "jogging, cell): pick-place puts the medium box on the tray, poses saves two poses, returns "
    "and loops, all does both. Writes DIR/demo.rrd (Rerun), DIR/summary.json and DIR/spotter.npz, "
    "prints a report and the command that opens the recording. Exit status 1 when the task failed. "
    "With --enroll K the spotter is instead the population spotter (trained once on simulated "
    "users, cached in --population, default DIR/population.npz) enrolled from K demonstrations "
    "of every gesture of --user. --episode FILE also writes the session tick by tick (for "
    "'export --format lerobot'). --episodes N runs N sessions of the same operator and spotter "
    "(session seeds --seed, --seed+1, ...; the spotter is trained once, with --seed), writing "
    "DIR/episode-NNN.npz and DIR/episode-NNN.rrd for each and DIR/summary.json for all; with "
    "--dataset OUT they become a LeRobot v3.0 dataset in OUT (docs/datasets.md), and with "
    "--dataset-camera NAME it holds that model camera's frames as MP4 (one per row). Exit status 1 "
    "when any episode's task failed (the dataset holds them all; meta/teleop.json says which). "
    "Another gesture set: --handshapes FILE (the simulated hand's "
    "shapes, default the paper's thirty) and --command-map FILE (gesture + button -> command, "
    "default Table I); the spotter learns the map's gestures and the operator uses the map "
    "(docs/demo.md, 'Another gesture set')."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from teleop.operator.task_names import TASK_NAMES

    parser.add_argument(
        "--out", type=Path, default=Path("out"), metavar="DIR", help="output folder (default out/)"
    )
    common.add_seed(parser, 0, "seed of the run (default 0)")
    parser.add_argument(
        "--user", type=common.positive_int, default=1, help="synthetic user id (default 1)"
    )
    parser.add_argument(
        "--task", choices=TASK_NAMES, default="all", help="what the operator does (default all)"
    )
    common.add_mode(parser, "hold", "hold (hold-to-jog, default) or latched")
    parser.add_argument(
        "--config",
        default="ours",
        metavar="NAME|FILE",
        help="the spotter: ours (default) or paper, as Test 2 of reproduce trains them (paper: "
        "the closed-loop baseline), or a JSON file of SpotterConfig fields",
    )
    parser.add_argument(
        "--handshapes",
        type=Path,
        metavar="JSON",
        help="the simulated hand's shape library (default: the shipped one, the paper's G1-G30)",
    )
    parser.add_argument(
        "--command-map",
        type=Path,
        metavar="JSON",
        help="a command table (default: the paper's Table I); its gestures are the ones the "
        "spotter learns and must be shapes of --handshapes",
    )
    parser.add_argument(
        "--speed",
        type=float,
        metavar="M_PER_S",
        help="jog speed [m/s] (default 0.10 hold-to-jog, 0.05 latched; limit: JogConfig's)",
    )
    parser.add_argument(
        "--enroll",
        type=common.positive_int,
        metavar="K",
        help="enroll the population spotter from K demonstrations per gesture instead of "
        "training on 20",
    )
    parser.add_argument(
        "--population",
        type=Path,
        metavar="MODEL",
        help="with --enroll: the population model (built and written here when missing; "
        "default DIR/population.npz)",
    )
    common.add_robot(parser)
    parser.add_argument(
        "--episode",
        type=Path,
        metavar="FILE",
        help="also write the session tick by tick here (.npz: joint angles, speeds and targets, "
        "TCP, twist, command, gesture, suction; docs/file-formats.md)",
    )
    parser.add_argument(
        "--episodes",
        type=common.positive_int,
        metavar="N",
        help="run N sessions (seeds --seed, --seed+1, ...) with one spotter; each writes "
        "DIR/episode-NNN.npz and .rrd (default 1 with --dataset)",
    )
    parser.add_argument(
        "--dataset",
        type=Path,
        metavar="OUT",
        help="write the episodes as a LeRobot v3.0 dataset in folder OUT (new or empty; needs "
        "pip install 'glove-teleop[dataset]')",
    )
    export.add_camera_arguments(parser, "--dataset-camera")
    live.add_live_arguments(parser)
    common.add_common(parser, json_out=True)


def _say(args: argparse.Namespace, text: str) -> None:
    if not args.quiet:
        print(text, file=sys.stderr, flush=True)


def _closed_loop_line(doc: dict) -> str:
    eff = doc["efficiency"]
    lat = doc["latency_ms"]["intent_to_command"]["p50"]
    return (
        f"  false commands: {doc['false_commands']} ({doc['false_commands_per_hour']:.0f}/h), "
        f"of which motion {doc['false_motion_commands']} "
        f"({doc['false_motion_commands_per_hour']:.0f}/h), unintended motion "
        f"{doc['unintended_motion_m'] * 1e3:.0f} mm; task {_s(doc['task_time_s'])} against the "
        f"oracle's {_s(doc['oracle_time_s'])} (efficiency {'n/a' if eff is None else f'{eff:.2f}'})"
        f" at {doc['jog_speed_mps']:.2f} m/s; intent to command p50 "
        f"{'n/a' if lat is None else f'{lat:.0f} ms'}"
    )


def _s(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.1f} s"


def run(args: argparse.Namespace) -> int:
    live.prepare_offscreen(args)  # before mujoco is imported
    viewer = live.viewer_target(args)  # a window without a display fails before any work
    from teleop.operator.demo import DEMO_CONFIGS

    if args.config not in DEMO_CONFIGS and not Path(args.config).is_file():
        raise UsageError(
            f"--config {args.config}: expected {', '.join(DEMO_CONFIGS)} or a JSON file of "
            "SpotterConfig fields"
        )
    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    if not out.parent.is_dir() and out.parent != Path(""):
        raise UsageError(f"--out {out}: folder {out.parent} does not exist")
    if args.dataset is None and (
        args.dataset_camera is not None or args.dataset_camera_size is not None
    ):
        raise UsageError("--dataset-camera goes with --dataset OUT")
    many = args.episodes is not None or args.dataset is not None
    if many:
        _check_many(args)
    elif args.episode is not None and args.episode.suffix not in (".npz", ""):
        common.npz_out(args.episode, None, "--episode", what="episode file")  # exits 2
    out.mkdir(exist_ok=True)
    episode_path = (  # its folder may be --out, made just now
        None
        if many or args.episode is None
        else common.npz_out(args.episode, None, "--episode", what="episode file")
    )
    # one demo per folder: a second one would write the same demo.rrd.partial and summary.json
    with common.folder_lock(out, "demo"):
        return _run(args, out, viewer, many, episode_path)


def _run(
    args: argparse.Namespace,
    out: Path,
    viewer: ViewerTarget | None,
    many: bool,
    episode_path: Path | None,
) -> int:
    from glove.sim.handshapes import load_library
    from teleop.commands.command_map import CommandMap
    from teleop.operator.demo import (
        demo_gestures,
        demo_user,
        enroll_demo_spotter,
        run_demo,
        train_demo_spotter,
    )
    from teleop.operator.operator import check_command_map
    from teleop.operator.tasks import task_by_name
    from teleop.sim.robot import load_robot

    wall0 = time.perf_counter()
    robot_name = load_robot(args.robot).name
    task = task_by_name(args.task)
    library = load_library(args.handshapes)
    cmap = (
        CommandMap.from_json(args.command_map)
        if args.command_map is not None
        else CommandMap.paper()
    )
    if args.enroll is not None and (not library.is_shipped or cmap != CommandMap.paper()):
        raise UsageError(
            "--enroll: the population spotter is of Table I's gestures on the shipped shapes; "
            "drop --handshapes / --command-map"
        )
    gestures = demo_gestures(cmap, library)
    check_command_map(task, library, cmap)  # before any training
    user = demo_user(args.user, library)
    cache = out / "spotter.npz"
    if args.enroll is None:
        _say(args, f"demo: training the spotter of user {args.user} (seed {args.seed}) ...")
        spotter, trained, train_s = train_demo_spotter(
            user, args.seed, cache=cache, config=args.config, gestures=gestures
        )
        how = f"trained in {train_s:.1f} s" if trained else f"loaded from {cache}"
    else:
        pop = args.population if args.population is not None else out / "population.npz"
        _say(args, f"demo: enrolling user {args.user} from {args.enroll} demonstration(s) ...")
        spotter, built, train_s = enroll_demo_spotter(
            user, args.seed, args.enroll, population_cache=pop
        )
        spotter.save(cache)
        trained = True
        state = "built" if built else "loaded"
        how = f"enrolled in {train_s:.1f} s (population model {state}: {pop})"
    _say(args, f"demo: spotter {how}")
    if many:
        return _run_episodes(args, task, user, spotter, robot_name, trained, train_s, wall0, cmap)
    _say(args, f"demo: the operator performs {task.name!r} ({args.mode}) ...")
    progress = common.Progress("demo session [s]", quiet=args.quiet)

    def tick(sim_s: float) -> None:
        progress.update(1, f"{sim_s:.0f} s simulated")

    rrd = out / "demo.rrd"
    # SIGTERM / SIGHUP stop the session as Ctrl-C does: the arm brakes, the recording and
    # summary.json are written with what was done; they are written inside the block, so a second
    # signal waits for them
    with common.sigterm_as_interrupt() as signals:
        try:
            result = run_demo(
                task,
                user,
                spotter,
                seed=args.seed,
                mode=args.mode,
                rrd=rrd,
                progress=tick,
                viewer=viewer,
                extras_for=lambda cell: live.Extras(args, cell),
                jog_speed_mps=args.speed,
                robot=args.robot,
                command_map=cmap,
                episode=episode_path is not None,
            )
        except KeyboardInterrupt:
            # outside the session (its start, its scoring): no figures, but an honest summary
            progress.done()
            how = signals[0] if signals else "Ctrl-C"
            common.write_json(
                out / "summary.json",
                {
                    "robot": robot_name,
                    "task": task.name,
                    "seed": args.seed,
                    "user": args.user,
                    "mode": args.mode,
                    "task_success": False,
                    "ended_by": how.lower() if signals else "interrupted",
                    "rrd": str(rrd) if rrd.is_file() else None,
                    "spotter": str(cache),
                    "wall_s": time.perf_counter() - wall0,
                },
            )
            raise TaskFailed(
                f"stopped by {how} outside the session; {out / 'summary.json'} says so"
            ) from None
        progress.done()
        wall = time.perf_counter() - wall0
        doc = result.to_dict()
        if signals and result.ended_by == "interrupted":
            doc["ended_by"] = signals[0].lower()  # "sigterm", "sighup"
        doc["spotter_trained"] = trained
        doc["config"] = args.config if args.enroll is None else "enrolled"
        doc["enroll_k"] = args.enroll
        doc["training_s"] = train_s
        doc["wall_s"] = wall
        doc["realtime_factor"] = (
            result.sim_s / result.session_wall_s if result.session_wall_s else None
        )
        doc["command_map"] = cmap.name
        doc["handshapes"] = library.describe()
        doc["rrd"] = str(rrd)
        doc["spotter"] = str(cache)
        if episode_path is not None and result.episode is not None:
            result.episode.save(episode_path)
            doc["episode"] = str(episode_path)
        common.write_json(out / "summary.json", doc)
        if args.json is not None:
            common.write_json(args.json, doc)
    err = result.placement_error_m
    gesture_set = "" if cmap == CommandMap.paper() else f", {len(gestures)} gestures {cmap.name}"
    lines = [
        f"demo {task.name} ({robot_name}, user {args.user}, seed {args.seed}, {args.mode}"
        f"{gesture_set}): " + ("SUCCESS" if result.task_success else "FAILED"),
        f"  placement error: {'n/a' if err is None else f'{err * 1e3:.1f} mm'}"
        + ("" if result.box_on_tray is None else f", box on tray: {result.box_on_tray}"),
        f"  gestures: {result.score.intended} intended, {result.score.reported} reported; "
        f"substitutions {result.score.substitutions}, insertions {result.score.insertions}, "
        f"deletions {result.score.deletions}; corrections {result.corrections}",
        _closed_loop_line(doc),
        f"  {result.sim_s:.1f} s simulated, real-time factor {doc['realtime_factor']:.1f}, "
        f"wall {wall:.1f} s (training {train_s:.1f} s)",
        f"  wrote {out / 'summary.json'}, {cache}"
        + (f", {episode_path}" if "episode" in doc else "")
        + f"; {live.viewing_hint(rrd)}",
    ]
    if result.gave_up:
        lines.insert(1, f"  the operator gave up: {result.gave_up}")
    print("\n".join(lines))
    if result.ended_by == "interrupted":
        raise TaskFailed(
            f"stopped by {(signals[0] if signals else 'Ctrl-C')} after {result.sim_s:.1f} s; the "
            f"arm was braked and {out / 'summary.json'} holds what was done"
        )
    if not result.task_success:
        raise TaskFailed(f"task {task.name} not done ({result.gave_up or 'see summary.json'})")
    return 0


def _check_many(args: argparse.Namespace) -> None:
    """``--episodes`` / ``--dataset``: the options that do not go with them, and OUT, before any
    work."""
    if args.episode is not None:
        raise UsageError(
            "--episode FILE is for one session; with --episodes/--dataset the episodes are "
            "written to DIR/episode-NNN.npz"
        )
    for opt in ("spawn", "connect", "serve", "viewer", "video"):
        if getattr(args, opt, None):
            raise UsageError(f"--{opt} is for one session, not with --episodes/--dataset")
    ds: Path | None = args.dataset
    if ds is not None:
        from teleop.dataset.lerobot import require_pyarrow

        require_pyarrow()  # exit 2 naming the extra, before any work
        if ds.exists() and (not ds.is_dir() or any(ds.iterdir())):
            raise UsageError(f"--dataset {ds}: exists and is not an empty folder")
        if not ds.parent.is_dir() and ds.parent != Path(""):
            raise UsageError(f"--dataset {ds}: folder {ds.parent} does not exist")
    camera = export.dataset_camera(
        args.dataset_camera, args.dataset_camera_size, "--dataset-camera"
    )
    if camera is not None:
        if ds is None:
            raise UsageError("--dataset-camera goes with --dataset OUT")
        export.check_dataset_camera(args.robot, camera, "--dataset-camera")
    args.camera_spec = camera


def _run_episodes(
    args: argparse.Namespace,
    task: Task,
    user: SyntheticUser,
    spotter: Spotter,
    robot_name: str,
    trained: bool,
    train_s: float,
    wall0: float,
    cmap: CommandMap,
) -> int:
    """``--episodes N [--dataset OUT]``: N sessions of one operator and spotter, then the
    dataset."""
    from teleop.operator.demo import run_demo

    out: Path = args.out
    n = args.episodes if args.episodes is not None else 1
    episodes = []
    rows = []
    progress = common.Progress("demo episodes", total=n, quiet=args.quiet)
    for k in range(n):
        seed = args.seed + k
        _say(args, f"demo: episode {k + 1}/{n}: the operator performs {task.name!r} (seed {seed})")
        stem = out / f"episode-{k:03d}"
        result = run_demo(
            task,
            user,
            spotter,
            seed=seed,
            mode=args.mode,
            rrd=stem.with_suffix(".rrd"),
            jog_speed_mps=args.speed,
            robot=args.robot,
            episode=True,
            command_map=cmap,
        )
        assert result.episode is not None
        result.episode.save(stem.with_suffix(".npz"))
        episodes.append(result.episode)
        rows.append(
            {
                "episode_index": k,
                "seed": seed,
                "task_success": result.task_success,
                "placement_error_m": result.placement_error_m,
                "false_commands": result.closed_loop.to_dict()["false_commands"],
                "sim_s": result.sim_s,
                "session_wall_s": result.session_wall_s,
                "ticks": len(result.episode),
                "episode": str(stem.with_suffix(".npz")),
                "rrd": str(stem.with_suffix(".rrd")),
            }
        )
        progress.update(1, f"episode {k + 1}")
        if result.ended_by == "interrupted":
            progress.done()
            raise TaskFailed(f"stopped by Ctrl-C in episode {k + 1}; {k} episode(s) written")
    progress.done()
    summary = None
    if args.dataset is not None:
        from teleop.cli.export import dataset_line
        from teleop.dataset.lerobot import write_lerobot_dataset

        camera = args.camera_spec
        frames = common.Progress(
            "demo camera frames",
            total=n,
            unit="episodes",
            quiet=camera is None or args.quiet,
        )
        summary = write_lerobot_dataset(
            episodes,
            args.dataset,
            extras={"sources": [r["episode"] for r in rows]},
            camera=camera,
            progress=lambda k: frames.update(1, f"episode {k + 1}"),
        )
        frames.done()
    wall = time.perf_counter() - wall0
    doc = {
        "robot": robot_name,
        "task": task.name,
        "user": args.user,
        "mode": args.mode,
        "seeds": [r["seed"] for r in rows],
        "episodes": rows,
        "successes": sum(bool(r["task_success"]) for r in rows),
        "spotter_trained": trained,
        "command_map": cmap.name,
        "training_s": train_s,
        "wall_s": wall,
        "dataset": None if summary is None else summary.to_dict(),
    }
    common.write_json(out / "summary.json", doc)
    if args.json is not None:
        common.write_json(args.json, doc)
    lines = [
        f"demo {task.name} ({robot_name}, user {args.user}, seeds {args.seed}-{args.seed + n - 1}, "
        f"{args.mode}): {doc['successes']} of {n} episodes succeeded"
    ]
    for r in rows:
        err = r["placement_error_m"]
        lines.append(
            f"  episode {r['episode_index']} (seed {r['seed']}): "
            + ("SUCCESS" if r["task_success"] else "FAILED")
            + f", {r['ticks']} frames, {r['sim_s']:.1f} s simulated"
            + ("" if err is None else f", placement error {err * 1e3:.1f} mm")
            + f", false commands {r['false_commands']}"
        )
    if summary is not None:
        lines.append(f"  {dataset_line(summary)}")
    lines.append(f"  wall {wall:.1f} s (training {train_s:.1f} s); wrote {out / 'summary.json'}")
    print("\n".join(lines))
    if doc["successes"] < n:
        raise TaskFailed(f"{n - doc['successes']} of {n} episodes failed (see summary.json)")
    return 0
