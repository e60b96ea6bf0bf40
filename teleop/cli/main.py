"""``glove-teleop``: one console script, one module per subcommand.

Each subcommand lives in ``teleop/cli/<name>.py`` and defines ``HELP`` (one line), ``add_arguments(parser)``
and ``run(args) -> int``. Subcommand modules import heavy libraries (mujoco, mink, rerun) inside ``run`` so
that ``--help`` and the glove-only subcommands start fast.

Exit status: 0 success, 2 bad usage or bad input (one line on stderr, no traceback), 1 a failed task.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from teleop.cli.common import INPUT_ERRORS, TaskFailed

SUBCOMMANDS = (
    "demo",
    "simulate",
    "info",
    "record",
    "train",
    "enroll",
    "evaluate",
    "reproduce",
    "jog",
    "run",
    "bench",
)
"""In the order ``--help`` lists them; a name whose module does not exist yet is skipped."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (DESIGN §6), pointing at ``--help``."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="glove-teleop",
        description="Data-glove gesture spotting (Neto et al.) driving a simulated MuJoCo robot cell.",
    )
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in SUBCOMMANDS:
        try:
            mod = importlib.import_module(f"teleop.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"teleop.cli.{name}":
                continue
            raise
        p = sub.add_parser(name, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(
        level=level, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr
    )
    try:
        return int(args._run(args) or 0)
    except INPUT_ERRORS as exc:
        print(f"glove-teleop {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except TaskFailed as exc:
        print(f"glove-teleop {args.command}: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"glove-teleop {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
