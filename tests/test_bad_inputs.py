"""No user mistake crashes, hangs or runs a mission: a table of bad inputs (issue 18).

Each case runs the real CLI in-process (`nava3_bt.cli.main`) and must give exit status 2
and one line naming the problem, within 5 s. The robot cases use the realman-can profile,
whose bus (socketcan can0) does not exist here: had a driver opened, the line would be
"cannot open the realman-can driver" instead of the problem. The cases that held before
this change are in the table too, so they stay held.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from nava3_bt.cli import build_parser, main
from nava3_bt.errors import UserError
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map
from nava3_bt.yaml_document import read_document

SECONDS = 5.0
OFFICE = Path(__file__).resolve().parents[1] / "sim_stubs" / "worlds" / "office.yaml"
CAMERA = "  driver: sim\n  mount: {height: 1.0}\n"


def world(area: str) -> str:
    return f"name: w\nareas:\n  - {{id: a, label: room, polygon: {area}}}\n"


def profile(camera: str = CAMERA) -> str:
    return (
        "name: p\ndriver: sim\nkinematics: unicycle\nfootprint_radius: 0.3\n"
        "limits: {max_linear: 0.5, max_angular: 1.0, max_linear_accel: 0.5,"
        " max_angular_accel: 1.0}\n"
        f"camera:\n{camera}"
    )


def alias_bomb() -> str:
    """About 360 bytes that expand to 9^9 nodes."""
    text, previous = "a: &a [x, x, x, x, x, x, x, x, x]\n", "a"
    for name in "bcdefghi":
        text += f"{name}: &{name} [{', '.join(['*' + previous] * 9)}]\n"
        previous = name
    return text


def models(section: str) -> str:
    return section + "\n"


OPENAI = "{backend: openai, base_url: 'http://127.0.0.1:9/v1', api_key_env: NAVA3_TEST_KEY"

# (id, files {name: text}, argv with {name} for a file's path, the problem's words)
CASES: list[tuple[str, dict[str, str], list[str], str]] = [
    # Run flags, simulation.
    ("rate-0", {}, ["run", "--rate", "0"], "--rate must be between 1 and 200, got 0"),
    ("rate-nan", {}, ["run", "--rate", "nan"], "--rate must be between 1 and 200, got nan"),
    ("rate-1e9", {}, ["run", "--rate", "1e9"], "--rate must be between 1 and 200"),
    ("views-0", {}, ["run", "--views", "0"], "--views must be between 1 and 72"),
    ("views-1000", {}, ["run", "--views", "1000"], "--views must be between 1 and 72"),
    ("timeout-neg", {}, ["run", "--timeout", "-1"], "--timeout must be a positive number"),
    ("timeout-nan", {}, ["run", "--timeout", "nan"], "--timeout must be a positive number"),
    ("timeout-0", {}, ["run", "--timeout", "0"], "--timeout must be a positive number"),
    ("waypoints-0", {}, ["run", "--waypoints-per-region", "0"], "--waypoints-per-region"),
    ("seed-neg", {}, ["run", "--seed", "-1"], "a seed is 0 or more"),
    ("seed-text", {}, ["run", "--seed", "x"], "expected a whole number"),
    ("latency-neg", {}, ["run", "--model-latency", "-1"], "--model-latency must be"),
    ("budget-0", {}, ["run", "--model-budget", "0"], "model time budget must be a positive"),
    ("budget-nan", {}, ["run", "--model-budget", "nan"], "model time budget must be a positive"),
    ("empty-instruction", {}, ["run", "--instruction", " "], "the instruction is empty"),
    ("unknown-world", {}, ["run", "--world", "atlantis"], "atlantis"),
    ("bad-start", {}, ["run", "--start", "1,2"], "expected X,Y,YAW"),
    ("goal-unknown", {}, ["run", "--goal", "unicorn_1"], "goal instance 'unicorn_1' is not"),
    (
        "record-missing-parents",
        {},
        ["run", "--record", "{tmp}/no/such/run.jsonl"],
        "--record {tmp}/no/such/run.jsonl: the folder {tmp}/no does not exist",
    ),
    ("record-folder", {}, ["run", "--record", "{tmp}"], "is a folder, not a file"),
    # Run flags, robot path: refused before any driver opens, with the same messages.
    ("robot-rate-0", {}, ["robot", "--rate", "0"], "--rate must be between 1 and 200"),
    ("robot-rate-1e9", {}, ["robot", "--rate", "1e9"], "--rate must be between 1 and 200"),
    ("robot-views-0", {}, ["robot", "--views", "0"], "--views must be between 1 and 72"),
    ("robot-timeout", {}, ["robot", "--timeout", "-1"], "--timeout must be a positive number"),
    ("robot-timeout-nan", {}, ["robot", "--timeout", "nan"], "--timeout must be a positive"),
    ("robot-world-flag", {}, ["robot", "--world", "office"], "--world describes the simulated"),
    ("robot-sim-pointer", {}, ["robot"], "the sim pointer needs the simulator"),
    # Worlds.
    (
        "world-60km",
        {"w.yaml": world("{min: [0, 0], max: [60000, 10]}")},
        ["run", "--world", "{w.yaml}"],
        "the world spans 60002 x 12 m: at most 1000 m a side",
    ),
    (
        "world-1km2",
        {"w.yaml": world("{min: [0, 0], max: [900, 900]}")},
        ["run", "--world", "{w.yaml}"],
        "over the limit of 4e+07",
    ),
    (
        "world-deep",
        {"w.yaml": "[" * 5000 + "]" * 5000},
        ["run", "--world", "{w.yaml}"],
        "nested deeper than 64 levels",
    ),
    (
        "world-alias-bomb",
        {"w.yaml": alias_bomb()},
        ["run", "--world", "{w.yaml}"],
        "expands to more than 50,000 YAML nodes through its aliases",
    ),
    (
        "world-huge",
        {"w.yaml": "name: w\n" + "# padding\n" * 120_000},
        ["run", "--world", "{w.yaml}"],
        "world file is 1.2 MB, over the limit of 1.0 MB",
    ),
    (
        "world-many-nodes",
        {"w.yaml": "name: w\nobjects:\n" + "  - {id: c, pose: [1, 1, 0]}\n" * 12_000},
        ["run", "--world", "{w.yaml}"],
        "world file has more than 50,000 YAML nodes",
    ),
    ("world-malformed", {"w.yaml": "name: [w\n"}, ["run", "--world", "{w.yaml}"], "malformed"),
    ("world-empty", {"w.yaml": ""}, ["run", "--world", "{w.yaml}"], "world file is empty"),
    (
        "world-binary",
        {"w.yaml": "\udcff"},
        ["run", "--world", "{w.yaml}"],
        "is not UTF-8 text",
    ),
    (
        "world-number-as-text",
        {"w.yaml": "name: w\ndefaults: {wall_height: 1.0e9x}\n"},
        ["run", "--world", "{w.yaml}"],
        "expected a number, got '1.0e9x'",
    ),
    # Robot profiles.
    (
        "camera-huge",
        {"p.yaml": profile(CAMERA + "  width: 100000\n  height: 100000\n")},
        ["run", "--robot", "{p.yaml}"],
        "camera.width: at most 4096 pixels a side, got 100000",
    ),
    (
        "robots-camera-huge",
        {"p.yaml": profile(CAMERA + "  width: 100000\n")},
        ["robots", "{p.yaml}"],
        "at most 4096 pixels a side",
    ),
    (
        "profile-deep",
        {"p.yaml": "a: " + "[" * 5000 + "]" * 5000},
        ["robots", "{p.yaml}"],
        "nested deeper than 64 levels",
    ),
    # Models files.
    (
        "retries-neg",
        {"m.yaml": models(f"pointer: {OPENAI}, max_retries: -3}}")},
        ["run", "--models", "{m.yaml}"],
        "pointer.max_retries must be between 0 and 10, got -3",
    ),
    (
        "timeout-zero",
        {"m.yaml": models(f"pointer: {OPENAI}, timeout: 0}}")},
        ["run", "--models", "{m.yaml}"],
        "pointer.timeout must be between 0.1 and 600, got 0",
    ),
    (
        "timeout-minus-one",
        {"m.yaml": models(f"reasoner: {OPENAI}, timeout: -1}}")},
        ["run", "--models", "{m.yaml}"],
        "reasoner.timeout must be between 0.1 and 600, got -1",
    ),
    (
        "timeout-inf",
        {"m.yaml": models(f"reasoner: {OPENAI}, timeout: .inf}}")},
        ["run", "--models", "{m.yaml}"],
        "reasoner.timeout must be between 0.1 and 600, got inf",
    ),
    (
        "convention-sideways",
        {"m.yaml": models(f"pointer: {OPENAI}, convention: sideways}}")},
        ["run", "--models", "{m.yaml}"],
        "pointer.convention: expected one of normalized, absolute, resized, 0-1000",
    ),
    (
        "prompt-placeholder",
        {"m.yaml": models("prompts: {point: 'Find the {object} please'}")},
        ["run", "--models", "{m.yaml}"],
        "prompt template 'point': unknown placeholder {object} (its placeholders: {query}",
    ),
    (
        "prompt-brace",
        {"m.yaml": models("prompts: {decide: 'continue or switch? {'}")},
        ["run", "--models", "{m.yaml}"],
        "prompt template 'decide':",
    ),
    (
        "prompt-unknown-name-sim-pointer",
        {"m.yaml": models("prompts: {pointing: 'Locate the {query}'}")},
        ["run", "--models", "{m.yaml}"],
        "unknown prompt template(s) pointing",
    ),
    (
        "models-alias-bomb",
        {"m.yaml": alias_bomb()},
        ["run", "--models", "{m.yaml}"],
        "models file expands to more than 50,000 YAML nodes",
    ),
    (
        "models-not-mapping",
        {"m.yaml": models("reasoner: [1, 2]")},
        ["run", "--models", "{m.yaml}"],
        "each a mapping",
    ),
    (
        "models-inline-key",
        {"m.yaml": models(f"pointer: {OPENAI}, api_key: sk-inline}}")},
        ["run", "--models", "{m.yaml}"],
        "pointer: unknown option(s) api_key",
    ),
    # Bench.
    ("bench-timeout", {}, ["bench", "--timeout", "-1"], "--timeout must be a positive number"),
    (
        "bench-out-file",
        {"results.txt": "not a folder\n"},
        ["bench", "--out", "{results.txt}", "--limit", "1"],
        "a file is there; bench writes a folder of results",
    ),
    ("bench-workers", {}, ["bench", "--workers", "0"], "must be at least 1"),
    # Maps.
    ("map-build-far-point", {}, ["map-build-far-point"], "over the limit of 1000 m a side"),
    ("map-build-missing", {}, ["map", "build", "{tmp}/none.ply", "--out", "{tmp}/m"], "no such"),
    (
        "map-build-not-a-ply",
        {"scan.ply": "garbage"},
        ["map", "build", "{scan.ply}", "--out", "{tmp}/m"],
        "not a readable .ply file: RPly: Wrong magic number",  # the library's noise, quoted
    ),
]


def _scan_with_a_far_point(path: Path) -> None:
    """An ASCII .ply of a floor patch and one point at 1e30 (open3d's voxel grid overflows)."""
    rng = np.random.default_rng(0)
    points = rng.uniform(0.0, [5.0, 5.0, 2.5], (400, 3))
    points = np.vstack([points, [1e30, 0.0, 1.0]])
    header = (
        f"ply\nformat ascii 1.0\nelement vertex {len(points)}\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n"
    )
    path.write_text(header + "\n".join(f"{x:g} {y:g} {z:g}" for x, y, z in points) + "\n")


@pytest.fixture(scope="module")
def office_map(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("office_map")
    write_map_directory(out, build_map(load_world("office")))
    return out


def _argv(argv: list[str], files: dict[str, Path], tmp: Path, office_map: Path) -> list[str]:
    def fill(text: str) -> str:
        text = text.replace("{tmp}", str(tmp))
        for name, path in files.items():
            text = text.replace("{" + name + "}", str(path))
        return text

    argv = [fill(a) for a in argv]
    if argv[0] == "run":
        return ["run", "--instruction", "I want a cup of coffee", "--view", "quiet", *argv[1:]]
    if argv[0] == "robot":
        return [
            "run",
            *("--map", str(office_map), "--robot", "realman-can"),
            *("--instruction", "I want a cup of coffee", "--view", "quiet", *argv[1:]),
        ]
    if argv[0] == "map-build-far-point":
        _scan_with_a_far_point(tmp / "far.ply")
        return ["map", "build", str(tmp / "far.ply"), "--out", str(tmp / "mapdir"), "--units", "m"]
    return argv


@pytest.mark.realtime  # each case is timed in wall-clock seconds
@pytest.mark.parametrize(
    ("files", "argv", "problem"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_a_bad_input_is_one_line_and_exit_2_within_5_s(
    files: dict[str, str], argv: list[str], problem: str, tmp_path: Path, office_map, capfd
) -> None:
    """capfd, not capsys: C libraries (open3d's RPly) write to file descriptor 2 directly."""
    paths = {}
    for name, text in files.items():
        paths[name] = tmp_path / name
        if text == "\udcff":
            paths[name].write_bytes(b"\xff\xfe\x00garbage")
        else:
            paths[name].write_text(text)
    args = _argv(argv, paths, tmp_path, office_map)
    began = time.monotonic()
    try:
        status = main(args)
    except SystemExit as exit:  # argparse's own errors: its usage, then one error line
        status = exit.code
    seconds = time.monotonic() - began
    captured = capfd.readouterr()
    errors = [line for line in captured.err.splitlines() if "error:" in line]
    problem = problem.replace("{tmp}", str(tmp_path))
    assert status == 2, captured.err
    assert len(errors) == 1 and problem in errors[0], captured.err
    assert "Traceback" not in captured.err and "cannot open the" not in captured.err
    assert seconds < SECONDS, f"{seconds:.1f} s"
    # Nothing but argparse's usage may come before the line (map build's library noise).
    other = [line for line in captured.err.splitlines() if line.strip() and "error:" not in line]
    assert all(line.startswith(("usage:", " ", "map: ")) for line in other), captured.err
    assert not (tmp_path / "no").exists()  # --record created no folders


def test_yaml_1_1_exponents_without_a_dot_or_sign_are_numbers(tmp_path: Path) -> None:
    path = tmp_path / "numbers.yaml"
    path.write_text("a: 1e300\nb: 1.0e9\nc: -2E3\nd: 12\ne: 1.5\nf: x1e3\ng: 1e\n")
    data, _ = read_document(path, "test file", UserError)
    assert data == {"a": 1e300, "b": 1e9, "c": -2000.0, "d": 12, "e": 1.5, "f": "x1e3", "g": "1e"}
    assert isinstance(data["d"], int)


def test_the_builtin_world_still_loads_within_the_limits() -> None:
    data, lines = read_document(OFFICE, "world file", UserError)
    assert data["name"] and lines.nodes < 50_000 // 10


@pytest.mark.parametrize("case", ["1e300", "1.0e9"])
def test_an_unquoted_exponent_in_a_world_is_a_number(tmp_path: Path, case: str) -> None:
    """ "expected a number, got '1e300'" was the error before: now the number is checked."""
    path = tmp_path / "w.yaml"
    path.write_text(world("{min: [0, 0], max: [10, 10]}") + f"defaults: {{wall_height: {case}}}\n")
    try:
        load_world(str(path))
    except UserError as error:
        assert "expected a number" not in str(error)


def test_help_documents_the_exit_statuses(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "0 success" in out and "2 a usage or configuration error" in out
    assert "130 interrupted by SIGINT" in out and "143 by SIGTERM" in out


def test_every_command_has_a_help_that_formats(capsys) -> None:
    """A stray % in a help text only breaks when --help is asked for: ask for each."""
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # argparse keeps them only here
    for name, command in commands.items():
        with pytest.raises(SystemExit) as stop:
            main([name, "--help"])
        assert stop.value.code == 0, name
        assert command.prog.endswith(name) and "usage:" in capsys.readouterr().out
