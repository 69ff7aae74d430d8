"""`nava3 bench`: run the paper's protocol on a task suite; `nava3 bench compare` joins runs."""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path

from nava3_bt.bench.results import SIM_NOTE
from nava3_bt.bench.task_file import builtin_suite_for, load_suite
from nava3_bt.cli.arguments import add_models_argument, add_seed_argument, add_world_argument
from nava3_bt.errors import UserError
from nava3_bt.limits import RATE_HZ
from nava3_bt.mission.assembly import check_run_values
from nava3_bt.mission.context import MissionSettings
from nava3_bt.models.registry import (
    POINTERS,
    REASONERS,
    SIM_POINTER,
    load_models_file,
    pointer_backend,
)
from nava3_bt.trees.variants import VARIANTS

# Successful office missions take 30-170 s of mission time; a search that has not found
# the target in 5 minutes has, in practice, failed (and costs 30 s of CPU per episode more).
BENCH_TIMEOUT = 300.0


def add_bench_command(subparsers: argparse._SubParsersAction) -> None:
    bench = subparsers.add_parser(
        "bench",
        help="benchmark: every task of a suite from N start conditions; the paper's Table 1",
        description="Run the NavA3 evaluation protocol in simulation: each task of the suite from N"
        " seeded start conditions (a free pose outside the goal's area and a sensor-noise draw), for"
        " each method (tree variant x reasoner x pointer). Episodes run in parallel worker processes,"
        " each with its own seed, so results do not depend on --workers; a rerun into the same --out"
        " skips finished episodes. Writes episodes.jsonl, results.json, results.md (the paper's"
        " Table 1 layout) and sr_per_scene.png. With the default sim pointer, perception is"
        " SIMULATED (ground-truth masks). `nava3 bench compare DIR ...` puts runs in one table."
        " Task file format: docs/bench.md.",
    )
    add_world_argument(bench, help="world of tasks that name none (default office)")
    bench.add_argument(
        "--tasks",
        default=None,
        metavar="FILE",
        help="task suite: a built-in name (office, ithor) or a .yaml/.jsonl file (default: the world's)",
    )
    bench.add_argument(
        "--episodes-per-task",
        type=int,
        default=5,
        metavar="N",
        help="start conditions per task (default 5)",
    )
    bench.add_argument(
        "--workers", type=int, default=2, metavar="N", help="parallel worker processes (default 2)"
    )
    bench.add_argument(
        "--variant",
        nargs="+",
        default=["full"],
        choices=VARIANTS,
        help="tree variants (ablations), default full",
    )
    bench.add_argument(
        "--reasoner",
        nargs="+",
        default=[None],
        choices=REASONERS,
        help="reasoner backends to sweep",
    )
    bench.add_argument(
        "--conditions",
        nargs="+",
        default=["ideal"],
        metavar="NAME|FILE",
        help="real-world conditions to sweep: ideal (default), realistic, realistic-navigation,"
        " harsh, or conditions .yaml files (docs/conditions.md); an episode with a contact fails"
        " unless the condition allows contacts",
    )
    bench.add_argument(
        "--pointer", nargs="+", default=[None], choices=POINTERS, help="pointer backends to sweep"
    )
    add_models_argument(bench, help="models file for HTTP/local backends")
    add_seed_argument(bench, help="base seed of the start conditions (default 0)")
    bench.add_argument(
        "--timeout",
        type=float,
        default=BENCH_TIMEOUT,
        metavar="SECONDS",
        help=f"mission time limit per episode, simulated seconds (default {BENCH_TIMEOUT:g})",
    )
    bench.add_argument(
        "--limit", type=int, default=None, metavar="N", help="only the first N tasks (a quick look)"
    )
    bench.add_argument(
        "--executor",
        default="process",
        choices=("process", "ray"),
        help="where episodes run (default process)",
    )
    bench.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="join this Ray cluster (default: start a local one)",
    )
    bench.add_argument(
        "--out",
        type=Path,
        default=Path("bench-out"),
        metavar="DIR",
        help="output directory (default bench-out)",
    )
    bench.set_defaults(handler=bench_command)
    actions = bench.add_subparsers(dest="bench_action", metavar="compare")
    compare = actions.add_parser(
        "compare",
        help="one table from several bench output directories",
        description="Join the results of several `nava3 bench` runs (same suite) into one table.",
    )
    compare.add_argument("dirs", nargs="+", type=Path, metavar="DIR")
    compare.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="also write results.md/json/png here"
    )
    compare.set_defaults(handler=compare_command)


def bench_command(args: argparse.Namespace) -> int:
    from nava3_bt.bench.bench_run import BenchRun
    from nava3_bt.bench.executors import make_executor
    from nava3_bt.bench.protocol import Method

    if (
        args.episodes_per_task < 1
        or args.workers < 1
        or (args.limit is not None and args.limit < 1)
    ):
        raise UserError("--episodes-per-task, --workers and --limit must be at least 1")
    # The same check as `nava3 run --timeout`: a negative limit would fail every episode.
    check_run_values(RATE_HZ[0], MissionSettings(mission_timeout=args.timeout))
    if args.out.exists() and not args.out.is_dir():
        raise UserError(f"--out {args.out}: a file is there; bench writes a folder of results")
    if not args.out.parent.is_dir():
        raise UserError(f"--out {args.out}: the folder {args.out.parent} does not exist")
    suite = load_suite(args.tasks or builtin_suite_for(args.world), world=args.world)
    if args.limit is not None:
        suite = type(suite)(name=suite.name, tasks=suite.tasks[: args.limit], source=suite.source)
    from nava3_bt.sim_stubs.conditions import load_conditions

    conditions = {c.name: c for c in (load_conditions(n) for n in args.conditions)}
    # Conditions outermost: each condition's methods stand together in the tables.
    methods = [
        Method(variant=v, reasoner=r, pointer=p, conditions=c)
        for c, v, r, p in itertools.product(conditions, args.variant, args.reasoner, args.pointer)
    ]
    run = BenchRun(
        out=args.out,
        suite=suite,
        methods=methods,
        episodes_per_task=args.episodes_per_task,
        seed=args.seed,
        models=load_models_file(args.models),
        settings=MissionSettings(mission_timeout=args.timeout),
        conditions=conditions,
    )
    total = len(run.specs())
    pointers = sorted({pointer_backend(m.pointer, run.models) for m in methods})
    perception = ", ".join(SIM_NOTE if p == SIM_POINTER else f"pointer {p}" for p in pointers)
    print(
        f"bench: suite {suite.name} ({len(suite.tasks)} tasks, {len(suite.scenes)} scenes) x"
        f" {args.episodes_per_task} starts x {len(methods)} method(s) = {total} episodes,"
        f" {args.workers} {args.executor} worker(s), out {args.out}; {perception}",
        file=sys.stderr,
    )
    executor = make_executor(args.executor, args.workers, args.ray_address)
    try:
        results = run.run(executor)
    finally:
        executor.close()
    print((args.out / "results.md").read_text())
    timing = results["timing"]
    print(
        f"{timing['episodes_run']} episodes in {timing['wall_s']:.0f} s:"
        f" {timing['episodes_per_minute']:.1f} episodes/min; wrote {args.out}/results.md,"
        " results.json, episodes.jsonl, sr_per_scene.png",
        file=sys.stderr,
    )
    return 0


def compare_command(args: argparse.Namespace) -> int:
    from nava3_bt.bench.bench_run import EPISODES
    from nava3_bt.bench.results import aggregate, markdown, write_results

    rows, metas = [], []
    for directory in args.dirs:
        results_file = directory / "results.json"
        if not results_file.exists() or not (directory / EPISODES).exists():
            raise UserError(
                f"{directory}: no results.json/episodes.jsonl (not a nava3 bench output)"
            )
        try:
            metas.append(json.loads(results_file.read_text()))
            episodes = (directory / EPISODES).read_text().splitlines()
            rows += [json.loads(line) for line in episodes if line]
        except json.JSONDecodeError as error:
            raise UserError(
                f"{directory}: a damaged results.json or episodes.jsonl ({error.msg})"
            ) from None
    suites = {m["suite"] for m in metas}
    if len(suites) > 1:
        raise UserError(
            f"these runs used different suites ({', '.join(sorted(suites))}): nothing to compare"
        )
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    meta = {
        k: metas[0][k]
        for k in ("suite", "suite_source", "episodes_per_task", "seed", "success_radius_m")
    }
    meta["method_specs"] = {k: v for m in metas for k, v in m["method_specs"].items()}
    # Each run's rows keep their method name; the same name twice is told apart by its folder.
    names = [m for meta_ in metas for m in meta_["methods"]]
    if len(names) != len(set(names)):
        for directory, meta_ in zip(args.dirs, metas, strict=True):
            for row in rows:
                if row["method"] in meta_["methods"] and row.get("_dir") is None:
                    row["_dir"] = str(directory)
        for row in rows:
            row["method"] = f"{row['method']} [{row['_dir']}]"
    results = aggregate(rows, scenes, meta)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        write_results(args.out, results, scenes)
    print(markdown(results, scenes))
    return 0
