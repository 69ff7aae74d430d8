"""One benchmark run into an output directory: plan the episodes, skip those already done
(resume), run the rest on an executor with a progress line, write the tables."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

from nava3_bt.bench.executors import EpisodeExecutor
from nava3_bt.bench.protocol import EpisodeSpec, Method, episode_seed
from nava3_bt.bench.results import aggregate, write_results
from nava3_bt.bench.task_file import TaskSuite
from nava3_bt.errors import UserError
from nava3_bt.mission.context import MissionSettings
from nava3_bt.sim_stubs.conditions import IDEAL, Conditions

EPISODES = "episodes.jsonl"
RUN_FILE = "run.json"


@dataclass
class BenchRun:
    out: Path
    suite: TaskSuite
    methods: list[Method]
    episodes_per_task: int = 5
    seed: int = 0
    models: dict[str, Any] = field(default_factory=dict)
    settings: MissionSettings = field(default_factory=MissionSettings)
    conditions: dict[str, Conditions] = field(default_factory=lambda: {IDEAL.name: IDEAL})

    def specs(self) -> list[EpisodeSpec]:
        return [
            EpisodeSpec(
                task=task,
                start_index=index,
                seed=episode_seed(self.seed, task.id, index),
                method=method,
                models=self.models,
                settings=self.settings,
                conditions=self.conditions[method.conditions],
            )
            for method in self.methods
            for task in self.suite.tasks
            for index in range(self.episodes_per_task)
        ]

    def _identity(self) -> dict[str, Any]:
        """What must match for episodes in `out` to be reused."""
        return {
            "suite": self.suite.name,
            "tasks": [asdict(t) for t in self.suite.tasks],
            "episodes_per_task": self.episodes_per_task,
            "seed": self.seed,
            "settings": asdict(self.settings),
        }

    def _check_out_dir(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        run_file = self.out / RUN_FILE
        identity = self._identity()
        if run_file.exists():
            try:
                previous = json.loads(run_file.read_text())
            except json.JSONDecodeError:
                raise UserError(f"{run_file}: unreadable; remove it or use another --out") from None
            changed = [k for k in identity if previous.get(k) != identity[k]]
            if changed:
                raise UserError(
                    f"{self.out} holds episodes of a run with other {', '.join(changed)}:"
                    " use another --out (or delete it) to start afresh"
                )
        run_file.write_text(json.dumps(identity, indent=1) + "\n")

    def done_rows(self) -> dict[str, dict[str, Any]]:
        path = self.out / EPISODES
        rows: dict[str, dict[str, Any]] = {}
        if path.exists():
            for line in path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut short by an interrupted run: that episode reruns
                rows[row["key"]] = row
        return rows

    def run(self, executor: EpisodeExecutor, progress: TextIO | None = None) -> dict[str, Any]:
        progress = progress or sys.stderr  # at call time: the caller may have redirected it
        self._check_out_dir()
        specs = self.specs()
        done = self.done_rows()
        todo = [s for s in specs if s.key not in done]
        if done:
            print(
                f"resuming: {len(specs) - len(todo)} of {len(specs)} episodes already in {self.out}",
                file=progress,
            )
        bar = ProgressBar(total=len(todo), stream=progress)
        began = time.perf_counter()
        with (self.out / EPISODES).open("a") as episodes:
            for row in executor.run(todo):
                done[row["key"]] = row
                episodes.write(json.dumps(row) + "\n")
                episodes.flush()  # a killed run keeps every finished episode
                bar.update(row["success"])
        wall = time.perf_counter() - began
        bar.finish()
        order = {s.key: i for i, s in enumerate(specs)}
        rows = sorted(
            (r for r in done.values() if r["key"] in order), key=lambda r: order[r["key"]]
        )
        # The file in plan order: the same bytes (timing aside) whatever ran it, however often.
        (self.out / EPISODES).write_text("".join(json.dumps(r) + "\n" for r in rows))
        meta = {
            "suite": self.suite.name,
            "suite_source": self.suite.source,
            "episodes_per_task": self.episodes_per_task,
            "seed": self.seed,
            "success_radius_m": self.settings.success_radius,
            "method_specs": {m.name: asdict(m) for m in self.methods},
            "conditions": {
                m.conditions: asdict(self.conditions[m.conditions]) for m in self.methods
            },
            "timing": {
                "episodes_run": len(todo),
                "wall_s": round(wall, 1),
                "workers": getattr(executor, "workers", 1),
                "executor": executor.name,
                "episodes_per_minute": round(60.0 * len(todo) / wall, 2) if wall > 0 else 0.0,
            },
        }
        results = aggregate(rows, self.suite.scenes, meta)
        write_results(self.out, results, self.suite.scenes)
        return results


class ProgressBar:
    """`[#####.....] 37/250  4.1 ep/min  ETA 0:52  SR 84%` on a terminal; lines otherwise."""

    def __init__(self, *, total: int, stream: TextIO) -> None:
        self.total = total
        self.stream = stream
        self.count = 0
        self.successes = 0
        self.began = time.perf_counter()
        self.tty = stream.isatty()
        self._last_line = 0

    def update(self, success: bool) -> None:
        self.count += 1
        self.successes += bool(success)
        elapsed = time.perf_counter() - self.began
        rate = self.count / elapsed * 60.0 if elapsed > 0 else 0.0
        eta = (self.total - self.count) / (rate / 60.0) if rate > 0 else 0.0
        filled = round(20 * self.count / max(self.total, 1))
        text = (
            f"[{'#' * filled}{'.' * (20 - filled)}] {self.count}/{self.total}"
            f"  {rate:.1f} ep/min  ETA {int(eta // 60)}:{int(eta % 60):02d}"
            f"  SR {100.0 * self.successes / self.count:.0f}%"
        )
        if self.tty:
            print("\r" + text, end="", file=self.stream, flush=True)
        elif self.count == self.total or self.count - self._last_line >= max(1, self.total // 20):
            self._last_line = self.count
            print(text, file=self.stream, flush=True)

    def finish(self) -> None:
        if self.tty and self.count:
            print(file=self.stream)
