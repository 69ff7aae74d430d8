"""The `nava3` command line: one module per command, shared arguments in `arguments`."""

from __future__ import annotations

import argparse
import signal
import sys
import threading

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
from nava3_bt.redaction import redact
from nava3_bt.terminal_text import printable

EXIT_STATUSES = (
    "Exit status: 0 success; 1 the mission (or bench) failed; 2 a usage or configuration error"
    " (one line naming it, nothing opened or moved); 130 interrupted by SIGINT (Ctrl-C), 143 by"
    " SIGTERM, the base stopped and the drivers closed (docs/reliability.md)."
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="nava3",
        description="NavA3-BT: a behaviour-tree robot executive that understands a high-level request "
        "and finds the object that fulfils it: offline in the bundled simulated office, or on a "
        "RealMan base or Unitree Go2 (`nava3 robots`, `nava3 run --map`); see README.md.",
        epilog=EXIT_STATUSES,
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


class Terminated(BaseException):
    """SIGTERM outside a mission's own handler (start-up, a bench): unwinds like Ctrl-C."""


# Set by the handler: native code (torch loading weights) can swallow the Terminated it raises
# and throw something else in its place, which must still end as an interrupt, not a traceback.
_TERMINATE_RECEIVED = threading.Event()


def interrupted_status(signum: int) -> int:
    """The shell's convention: 128 + the signal's number (130 SIGINT, 143 SIGTERM)."""
    return 128 + int(signum)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    previous = _terminate_as_exception()
    try:
        return int(args.handler(args) or 0)
    except UserError as error:
        # A user's mistake: one line naming the problem, no traceback.
        print(f"nava3: error: {printable(redact(str(error)))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nava3: interrupted (SIGINT)", file=sys.stderr)
        return interrupted_status(signal.SIGINT)
    except Terminated:
        print("nava3: interrupted (SIGTERM)", file=sys.stderr)
        return interrupted_status(signal.SIGTERM)
    except Exception:
        if not _TERMINATE_RECEIVED.is_set():
            raise
        print("nava3: interrupted (SIGTERM)", file=sys.stderr)
        return interrupted_status(signal.SIGTERM)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _terminate_as_exception():
    """SIGTERM raises Terminated, so every `finally` (driver closes) runs on the way out; a
    mission's runner installs its own handler while it ticks. Main thread only."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def terminate(signum: int, frame: object) -> None:
        _TERMINATE_RECEIVED.set()
        raise Terminated

    return signal.signal(signal.SIGTERM, terminate)
