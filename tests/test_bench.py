"""`nava3 bench`: task files, a 3-task suite end to end, resume, determinism across workers."""

from __future__ import annotations

import json
import os
import textwrap
from collections import Counter
from pathlib import Path

import cv2
import pytest

from nava3_bt.bench.bench_run import BenchRun
from nava3_bt.bench.executors import ProcessExecutor
from nava3_bt.bench.protocol import (
    TIMING_FIELDS,
    Method,
    episode_seed,
    sample_start,
    world_and_map,
)
from nava3_bt.bench.task_file import TaskFileError, load_suite
from nava3_bt.cli import main
from nava3_bt.errors import UserError
from nava3_bt.mission.context import MissionSettings

MINI = """\
name: mini
world: office
tasks:
  - {id: coffee, scene: Tea Room, goal: coffee_machine, instruction: I want a cup of coffee}
  - {id: water, goal: water_dispenser, instruction: "I'm thirsty"}
  - {id: print, scene: Workstation, goal: printer, instruction: I need to print my slides}
"""


def _write(tmp_path: Path, text: str, name: str = "tasks.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def _rows(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]


def _without_timing(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if k not in TIMING_FIELDS} for row in rows]


# The tests that read `mini_run` share one test worker: a module fixture is built once per
# worker, and split over two workers it ran twice (70 s each).
ON_MINI_RUN = pytest.mark.xdist_group("mini-run")


@pytest.fixture(scope="module")
def mini_run(tmp_path_factory) -> Path:
    """The mini suite, 2 starts per task, on 2 worker processes."""
    tmp = tmp_path_factory.mktemp("bench")
    out = tmp / "out"
    suite = load_suite(str(_write(tmp, MINI)))
    BenchRun(out=out, suite=suite, methods=[Method()], episodes_per_task=2).run(
        ProcessExecutor(workers=2)
    )
    return out


def test_builtin_suites_check_out() -> None:
    office = load_suite("office")
    assert len(office.tasks) == 50
    assert office.scenes == [
        "Meeting Room A",
        "Meeting Room B",
        "Tea Room",
        "Workstation",
        "Balcony",
    ]
    assert all(sum(t.scene == s for t in office.tasks) == 10 for s in office.scenes)
    ithor = load_suite("ithor")
    assert len(ithor.tasks) >= 20 and len({t.world for t in ithor.tasks}) >= 4


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("goal: printer", "goal: printr"), "goal 'printr' is not an instance of world 'office'"),
        (
            ("scene: Workstation", "scene: Balcony"),
            "goal 'printer' is in 'Workstation', not 'Balcony'",
        ),
        (("id: water", "id: coffee"), "tasks.yaml:5: id: task id 'coffee' appears twice"),
        (
            ("instruction: I need to print my slides", "instruction: '  '"),
            "expected non-empty text",
        ),
        (
            (
                "goal: printer, instruction: I need to print my slides",
                "goal: printer, instruction: I want a cup of coffee",
            ),
            "has two goals",
        ),
        (("{id: water,", "{id: water, colour: red,"), "unknown key 'colour'"),
        (("world: office", "world: offise"), "unknown world 'offise'"),
    ],
)
def test_task_file_mistakes_are_named(tmp_path: Path, change, message) -> None:
    path = _write(tmp_path, MINI.replace(*change))
    with pytest.raises(TaskFileError, match=None) as error:
        load_suite(str(path))
    assert message in str(error.value) and str(path) in str(error.value)


def test_jsonl_task_files_and_their_errors(tmp_path: Path, capsys) -> None:
    good = _write(
        tmp_path,
        '{"id": "a", "instruction": "I want a cup of coffee", "goal": "coffee_machine"}\n',
        "t.jsonl",
    )
    suite = load_suite(str(good), world="office")
    assert suite.tasks[0].scene == "Tea Room"
    bad = _write(tmp_path, '{"id": "a", "instruction": "coffee"\n', "bad.jsonl")
    with pytest.raises(TaskFileError, match=r"bad.jsonl:1: not JSON"):
        load_suite(str(bad), world="office")
    assert main(["bench", "--tasks", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "not JSON" in capsys.readouterr().err
    twice = _write(
        tmp_path,
        '{"id": "a", "instruction": "I want a cup of coffee", "goal": "coffee_machine"}\n\n'
        '{"id": "a", "instruction": "I am thirsty", "goal": "water_dispenser"}\n',
        "twice.jsonl",
    )
    with pytest.raises(TaskFileError, match=r"twice.jsonl:3: id: task id 'a' appears twice"):
        load_suite(str(twice), world="office")
    odd = _write(
        tmp_path, '{"id": "b", "instruction": "x", "goal": "tv_a", "colour": 1}\n', "o.jsonl"
    )
    with pytest.raises(TaskFileError, match=r"o.jsonl:1: colour: unknown key 'colour'"):
        load_suite(str(odd), world="office")


def test_start_poses_are_free_outside_the_goal_area_and_seeded() -> None:
    world, _, planner = world_and_map("office")
    tea = next(a for a in world.areas if a.label == "Tea Room")
    starts = [sample_start(world, planner, "coffee_machine", seed) for seed in range(20)]
    assert all(planner.is_traversable((p.x, p.y)) for p in starts)
    assert not any(
        tea.shape.contains(__import__("shapely").geometry.Point(p.x, p.y)) for p in starts
    )
    assert sample_start(world, planner, "coffee_machine", 3) == starts[3]


def test_no_start_pose_is_in_a_pocket_the_robot_cannot_leave() -> None:
    """The aisle between the workstation's two rows of chairs is free floor the footprint
    fits on, but no path leads out of it: mra-02's first start stood there and the episode
    searched the aisle until the time ran out."""
    world, _, planner = world_and_map("office")
    aisle = (2.876, 2.306)  # the start the old sampler drew for mra-02, start 0
    assert planner.is_traversable(aisle) and not planner.in_open_floor(aisle)
    assert not planner.reachable(aisle, (13.06, 9.7))  # the tea room: nowhere from there
    assert planner.is_traversable((13.06, 9.7))
    start = sample_start(world, planner, "tv_a", episode_seed(0, "mra-02", 0))
    assert planner.in_open_floor((start.x, start.y)), start


@ON_MINI_RUN
def test_mini_suite_end_to_end(mini_run: Path) -> None:
    rows = _rows(mini_run)
    assert [r["task_id"] for r in rows] == ["coffee", "coffee", "water", "water", "print", "print"]
    results = json.loads((mini_run / "results.json").read_text())
    method = results["methods"]["full"]
    # The tables are the episodes, recomputed here.
    assert method["overall"]["sr"] == pytest.approx(sum(r["success"] for r in rows) / 6, abs=1e-4)
    tea = [r for r in rows if r["scene"] == "Tea Room"]
    ne = sum(r["navigation_error_m"] for r in tea) / len(tea)
    assert method["scenes"]["Tea Room"]["ne_mean_m"] == pytest.approx(ne, abs=1e-3)
    assert method["scenes"]["Tea Room"]["episodes"] == 4
    for row in rows:
        assert (row["spl"] > 0) == row["success"] and 0.0 <= row["spl"] <= 1.0
        assert row["perception"].startswith("SIMULATED")
    table = (mini_run / "results.md").read_text()
    assert "| Method | Tea Room NE↓ | Tea Room SR↑ | Workstation NE↓ | Workstation SR↑ |" in table
    assert "NavA3, paper Table 1 (real world)" in table and "SIMULATED" in table
    image = cv2.imread(str(mini_run / "sr_per_scene.png"))
    assert image is not None and image.shape[0] > 200 and image.std() > 5


def test_a_rerun_resumes(tmp_path: Path, capsys) -> None:
    # Its own short run: resuming does not depend on what the episodes did, and a rerun of
    # a full-length episode is most of a minute.
    suite = load_suite(str(_write(tmp_path, MINI)))
    suite = type(suite)(name=suite.name, tasks=suite.tasks[:2], source=suite.source)
    out = tmp_path / "short"
    short = MissionSettings(mission_timeout=15.0)

    def run(episodes: int = 1) -> dict:
        return BenchRun(
            out=out, suite=suite, methods=[Method()], episodes_per_task=episodes, settings=short
        ).run(ProcessExecutor(workers=1))

    run()
    lines = (out / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 2
    (out / "episodes.jsonl").write_text(lines[0] + "\n" + lines[1][:20])  # cut short
    results = run()
    assert results["timing"]["episodes_run"] == 1
    assert "resuming: 1 of 2 episodes" in capsys.readouterr().err
    assert _without_timing(_rows(out)) == _without_timing([json.loads(x) for x in lines])
    with pytest.raises(Exception, match="other episodes_per_task"):
        run(episodes=3)


@ON_MINI_RUN
def test_one_worker_gives_the_same_episodes_as_two(mini_run: Path, tmp_path: Path) -> None:
    # One task's episodes (a seed comes from the task's name and the start's index, not
    # from the order or the worker), against the same episodes run on two workers.
    suite = load_suite(str(_write(tmp_path, MINI)))
    suite = type(suite)(name=suite.name, tasks=suite.tasks[:1], source=suite.source)
    out = tmp_path / "one"
    BenchRun(out=out, suite=suite, methods=[Method()], episodes_per_task=2).run(
        ProcessExecutor(workers=1)
    )
    two = [r for r in _rows(mini_run) if r["task_id"] == suite.tasks[0].id]
    assert len(two) == 2
    assert _without_timing(_rows(out)) == _without_timing(two)


def _worker_pid(spec: object) -> dict:
    return {"pid": os.getpid()}


def test_workers_are_replaced_after_their_share_of_episodes() -> None:
    # A worker's memory grows episode by episode under noisy conditions; a long bench
    # must not keep one worker for all of them.
    executor = ProcessExecutor(workers=2, episode=_worker_pid, episodes_per_worker=2)
    per_worker = Counter(row["pid"] for row in executor.run(range(6)))
    assert sum(per_worker.values()) == 6
    assert max(per_worker.values()) <= 2 and len(per_worker) >= 3
    with pytest.raises(UserError, match="episodes per worker must be at least 1"):
        ProcessExecutor(workers=2, episodes_per_worker=0)


@ON_MINI_RUN
def test_a_run_mixing_perceptions_says_which_each_method_measured(
    mini_run: Path, tmp_path: Path
) -> None:
    # The same rows relabelled as another method's, pointed by a VLM: the joined table must
    # not file them under the sim run's SIMULATED line.
    vlm = tmp_path / "vlm"
    vlm.mkdir()
    meta = json.loads((mini_run / "results.json").read_text())
    meta["methods"] = {"full pointer=openai": meta["methods"]["full"]}
    meta["method_specs"] = {"full pointer=openai": meta["method_specs"]["full"]}
    (vlm / "results.json").write_text(json.dumps(meta))
    rows = [json.loads(line) for line in (mini_run / "episodes.jsonl").read_text().splitlines()]
    for row in rows:
        row["method"], row["perception"] = "full pointer=openai", "openai:test-vlm"
    (vlm / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "joined"
    assert main(["bench", "compare", str(mini_run), str(vlm), "--out", str(out)]) == 0
    table = (out / "results.md").read_text()
    assert "- full: SIMULATED perception" in table
    assert "- full pointer=openai: openai:test-vlm" in table
    results = json.loads((out / "results.json").read_text())
    assert results["methods"]["full pointer=openai"]["perception"] == "openai:test-vlm"


@ON_MINI_RUN
def test_compare_joins_runs(mini_run: Path, tmp_path: Path, capsys) -> None:
    assert (
        main(["bench", "compare", str(mini_run), str(mini_run), "--out", str(tmp_path / "c")]) == 0
    )
    table = capsys.readouterr().out
    # Table 1, the real-world conditions table and the failures list each name the method.
    assert table.count(f"full [{mini_run}]") == 3
    assert (tmp_path / "c" / "sr_per_scene.png").exists()
    assert main(["bench", "compare", str(tmp_path)]) == 2
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "results.json").write_text("{not json")
    (damaged / "episodes.jsonl").write_text("")
    assert main(["bench", "compare", str(damaged)]) == 2
    assert "a damaged results.json" in capsys.readouterr().err


@ON_MINI_RUN
def test_ray_executor_on_a_local_ray(mini_run: Path, tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="the ray extra is not installed")
    from nava3_bt.bench.executors import RayExecutor

    suite = load_suite(str(_write(tmp_path, MINI)))
    suite = type(suite)(name=suite.name, tasks=suite.tasks[:2], source=suite.source)
    executor = RayExecutor(workers=2)
    try:
        BenchRun(out=tmp_path / "ray", suite=suite, methods=[Method()], episodes_per_task=1).run(
            executor
        )
    finally:
        executor.close()
    # The first start of each task, as the process workers ran it.
    process = [
        r
        for r in _rows(mini_run)
        if r["start_index"] == 0 and r["task_id"] in {t.id for t in suite.tasks}
    ]
    assert len(process) == 2
    assert _without_timing(_rows(tmp_path / "ray")) == _without_timing(process)
