"""The `nava3` command line."""

from __future__ import annotations

import argparse
import sys

from nava3_bt import __version__
from nava3_bt.bench.bench_command import add_bench_command
from nava3_bt.errors import UserError
from nava3_bt.mapping.map_command import add_map_commands
from nava3_bt.point_command import add_point_command
from nava3_bt.reason_command import add_reason_command
from nava3_bt.robots_command import add_robots_command
from nava3_bt.run_command import add_run_command
from nava3_bt.sim_commands import add_sim_commands
from nava3_bt.visualisation.replay_command import add_replay_command
from nava3_bt.visualisation.tree_command import add_tree_command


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


if __name__ == "__main__":
    sys.exit(main())
