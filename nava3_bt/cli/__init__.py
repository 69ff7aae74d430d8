"""The `nava3` command line: one module per command, shared arguments in `arguments`."""

from __future__ import annotations

import argparse
import sys

from nava3_bt import __version__
from nava3_bt.cli.bench import add_bench_command
from nava3_bt.cli.map import add_map_commands
from nava3_bt.cli.point import add_point_command
from nava3_bt.cli.reason import add_reason_command
from nava3_bt.cli.replay import add_replay_command
from nava3_bt.cli.robots import add_robots_command
from nava3_bt.cli.run import add_run_command
from nava3_bt.cli.sim import add_sim_commands
from nava3_bt.cli.tree import add_tree_command
from nava3_bt.errors import UserError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="nava3",
        description="NavA3-BT: a behaviour-tree robot executive that understands a high-level request "
        "and finds the object that fulfils it: offline in the bundled simulated office, or on a "
        "RealMan base or Unitree Go2 (`nava3 robots`, `nava3 run --map`); see README.md.",
    )
    parser.add_argument("--version", action="version", version=f"nava3-bt {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    add_run_command(subparsers)
    add_reason_command(subparsers)
    add_point_command(subparsers)
    add_sim_commands(subparsers)
    add_robots_command(subparsers)
    add_bench_command(subparsers)
    add_tree_command(subparsers)
    add_replay_command(subparsers)
    add_map_commands(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except UserError as error:
        # A user's mistake: one line naming the problem, no traceback.
        print(f"nava3: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nava3: interrupted", file=sys.stderr)
        return 130
