"""Benchmark task files: YAML suites (docs/bench.md) or JSONL, checked against their worlds."""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from shapely.geometry import Point

from nava3_bt.bench.scene_cache import ROBOT_RADIUS, free_points_near, world_and_map
from nava3_bt.errors import UserError
from nava3_bt.sim_stubs.world import World
from nava3_bt.yaml_document import (
    DocumentProblem,
    Section,
    items,
    located_problems,
    read_document,
    text,
)

SUITE_PACKAGE = "nava3_bt.bench"
SUITE_DIR = "suites"
REACH_RADIUS = 0.95  # m: a goal must have free floor this close (success is 1 m)


class TaskFileError(UserError):
    """A task file that cannot be used: names the file, the line or task, and the problem."""


@dataclass(frozen=True)
class Task:
    id: str
    instruction: str
    goal: str  # the one instance id that fulfils the instruction
    world: str
    scene: str  # Table 1's column: the area (room) the goal is in
    notes: str = ""


@dataclass(frozen=True)
class TaskSuite:
    name: str
    tasks: tuple[Task, ...]
    source: str

    @property
    def scenes(self) -> list[str]:
        """Scenes in the order the file first names them."""
        return list(dict.fromkeys(task.scene for task in self.tasks))


def builtin_suite_for(world: str) -> str:
    """The built-in suite of a world name: office -> office, ithor:... -> ithor."""
    return "ithor" if world.startswith("ithor") else world


def suite_path(name_or_path: str) -> Path:
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml", ".jsonl") or candidate.exists():
        return candidate
    builtin = resources.files(SUITE_PACKAGE) / SUITE_DIR / f"{name_or_path}.yaml"
    if builtin.is_file():
        return Path(str(builtin))
    names = sorted(p.name[:-5] for p in (resources.files(SUITE_PACKAGE) / SUITE_DIR).iterdir())
    raise TaskFileError(
        f"no task suite {name_or_path!r}: built-in suites are {', '.join(names)}, or give a .yaml/.jsonl file"
    )


def goal_scene(world: World, goal: str) -> str:
    """The label of the area holding the goal instance (multi-room worlds: the room)."""
    centre = world.solid(goal).footprint().centroid
    inside = [a for a in world.areas if a.shape.contains(Point(centre.x, centre.y))]
    if not inside:
        raise KeyError(f"goal {goal!r} is outside every area of world {world.name!r}")
    area = min(inside, key=lambda a: a.shape.area)
    return area.label if len(world.areas) > 1 else f"{world.name.split(':')[-1]} {area.label}"


def load_suite(name_or_path: str, world: str | None = None) -> TaskSuite:
    """Read and check a suite; `world` (from --world) fills tasks that name none."""
    path = suite_path(name_or_path)
    if path.suffix == ".jsonl":
        raw, name = _read_jsonl(path), path.stem
        tasks = [_task(entry, f"{path}:{i}", world, "") for i, entry in raw]
        places = [f"{path}:{i}" for i, _ in raw]
    else:
        data, lines = read_document(path, "task file", TaskFileError)
        with located_problems(path, lines, TaskFileError):
            top = Section(data, "")
            name = top.get("name", text)
            default_world = top.get("world", text, world)
            top.get("description", text, "")
            entries = top.get("tasks", items)
            top.done()
            tasks = [
                _task(entry, f"tasks[{i}]", default_world, f"tasks[{i}]")
                for i, entry in enumerate(entries)
            ]
        places = [f"{path}:{lines.line(f'tasks[{i}]') or '?'}" for i in range(len(tasks))]
    if not tasks:
        raise TaskFileError(f"{path}: no tasks")
    _check_unique(tasks, places)
    return TaskSuite(name=name, tasks=tuple(tasks), source=str(path))


def _read_jsonl(path: Path) -> list[tuple[int, Any]]:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise TaskFileError(f"{path}: cannot read task file ({exc.strerror or exc})") from None
    out = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            out.append((number, json.loads(line)))
        except json.JSONDecodeError as exc:
            raise TaskFileError(f"{path}:{number}: not JSON ({exc.msg})") from None
    return out


def _task(entry: Any, where: str, default_world: str | None, key_path: str) -> Task:
    try:
        section = Section(entry, key_path)
        task_id = section.get("id", text)
        instruction = section.get("instruction", text)
        goal = section.get("goal", text)
        world_name = section.get("world", text, default_world)
        scene = section.get("scene", text, None)
        notes = section.get("notes", text, "")
        section.done()
    except DocumentProblem as problem:
        if not key_path:  # JSONL: name the line
            raise TaskFileError(f"{where}: {problem.path or 'task'}: {problem.message}") from None
        raise
    if world_name is None:
        raise DocumentProblem(
            key_path, f"task {task_id!r} names no world (and no --world was given)"
        )
    try:
        world, _, planner = world_and_map(world_name)
    except UserError as error:
        raise DocumentProblem(f"{key_path}.world" if key_path else where, str(error)) from None
    try:
        actual = goal_scene(world, goal)
    except KeyError:
        raise DocumentProblem(
            f"{key_path}.goal" if key_path else where,
            f"task {task_id!r}: goal {goal!r} is not an instance of world {world.name!r}",
        ) from None
    if not free_points_near(planner, world, goal, REACH_RADIUS):
        raise DocumentProblem(
            f"{key_path}.goal" if key_path else where,
            f"task {task_id!r}: no free floor within {REACH_RADIUS:g} m of {goal!r} that a"
            f" {ROBOT_RADIUS:g} m robot fits on: the task cannot succeed",
        )
    if scene is not None and scene != actual:
        raise DocumentProblem(
            f"{key_path}.scene" if key_path else where,
            f"task {task_id!r}: goal {goal!r} is in {actual!r}, not {scene!r}",
        )
    return Task(task_id, instruction, goal, world_name, actual, notes)


def _check_unique(tasks: list[Task], places: list[str]) -> None:
    """`places`: file:line of each task, for the message."""
    ids: dict[str, str] = {}
    goals: dict[tuple[str, str], str] = {}
    for task, place in zip(tasks, places, strict=True):
        if task.id in ids:
            raise TaskFileError(
                f"{place}: id: task id {task.id!r} appears twice (first at {ids[task.id]})"
            )
        ids[task.id] = place
        key = (task.world, task.instruction.lower())
        if goals.setdefault(key, task.goal) != task.goal:
            raise TaskFileError(
                f"{place}: task {task.id!r}: the same instruction in {task.world} has two goals"
                f" ({goals[key]!r} and {task.goal!r}); a task needs one"
            )
