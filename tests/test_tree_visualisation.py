"""Tree visualisation: every export parsed back against the tree, recording and replay, the
live view, and the HTML report loaded in a real headless Chromium."""

from __future__ import annotations

import io
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import py_trees
import pydot
import pytest

from nava3_bt.cli import main
from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.visualisation.live_view import CLEAR, LiveView
from nava3_bt.visualisation.run_recording import RunRecorder, read_recording
from nava3_bt.visualisation.run_report import redact
from nava3_bt.visualisation.tree_catalogue import TREES, build_tree, walk
from nava3_bt.visualisation.tree_export import btcpp_tag, is_custom

TEA_ROOM_DOOR = Pose2D(9.5, 5.6, 1.57)  # a short coffee mission


def _short_run(*extra: str) -> int:
    """`nava3 run` of the short coffee mission, quiet, with `extra` options."""
    start = f"{TEA_ROOM_DOOR.x},{TEA_ROOM_DOOR.y},90"
    return main(
        [
            "run",
            "--instruction",
            "I want a cup of coffee",
            "--start",
            start,
            "--view",
            "quiet",
            *extra,
        ]
    )


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> tuple[Path, SimMission, dict]:
    """One short mission, recorded; the report written through the CLI path's pieces."""
    out = tmp_path_factory.mktemp("run")
    mission = SimMission(
        SimMissionConfig(world="office", instruction="I want a cup of coffee", start=TEA_ROOM_DOOR)
    )
    recorder = RunRecorder(
        out / "run.jsonl",
        root=mission.root,
        context=mission.context,
        meta={"instruction": "coffee"},
        sensing=mission.sensing_view(),
    )
    stream = io.StringIO()
    live = LiveView(
        root=mission.root, context=mission.context, title="test", stream=stream, min_interval=0.0
    )
    report = mission.run(observers=[recorder, live])
    recorder.finish(report.as_dict())
    return out, mission, {"report": report, "live": stream.getvalue()}


@pytest.mark.parametrize("tree", list(TREES))
def test_text_formats_name_every_node(tree: str, capsys) -> None:
    assert main(["tree", "show", "--tree", tree, "--format", "unicode"]) == 0
    text = capsys.readouterr().out
    for info in walk(build_tree(tree)):
        assert info.node.name in text
        if info.reads:
            assert "reads " + ", ".join(info.reads) in text
    assert main(["tree", "show", "--tree", tree, "--format", "ascii", "--brief"]) == 0
    assert capsys.readouterr().out.isascii()


def test_dot_parses_back_to_the_same_tree(tmp_path: Path) -> None:
    assert main(["tree", "show", "--format", "dot", "--out", str(tmp_path / "t.dot")]) == 0
    (graph,) = pydot.graph_from_dot_file(str(tmp_path / "t.dot"))
    infos = list(walk(build_tree("nava3")))
    nodes = {
        n.get_name(): n.get_label().strip('"').split("\\n")[0]
        for n in graph.get_nodes()
        if re.fullmatch(r"n\d+", n.get_name())
    }
    assert sorted(nodes.values()) == sorted(i.node.name for i in infos)
    edges = {(nodes[e.get_source()], nodes[e.get_destination()]) for e in graph.get_edges()}
    expected = {(i.node.name, c.name) for i in infos for c in i.node.children}
    assert edges == expected


def _check_element(element: ET.Element, node: py_trees.behaviour.Behaviour) -> None:
    # BT.CPP v4's compact form: our own types are elements named by the type.
    expected = type(node).__name__ if is_custom(node) else btcpp_tag(node)
    assert element.tag == expected, (element.tag, node.name)
    assert element.get("name") == node.name
    children = list(element)
    assert len(children) == len(node.children), node.name
    for child_element, child in zip(children, node.children, strict=True):
        _check_element(child_element, child)


def test_btcpp_xml_parses_back_with_the_same_structure_and_ports(tmp_path: Path) -> None:
    path = tmp_path / "nava3.xml"
    assert main(["tree", "show", "--format", "btcpp-xml", "--out", str(path)]) == 0
    document = ET.parse(path).getroot()
    assert document.tag == "root" and document.get("BTCPP_format") == "4"
    assert document.get("main_tree_to_execute") == "NavA3"
    (tree,) = document.findall("BehaviorTree")
    root = build_tree("nava3")
    _check_element(tree[0], root)
    # Memory flags: the guards re-run every tick (reactive), the mission remembers.
    assert (
        tree[0].tag == "ReactiveSequence" and tree.find(".//Sequence[@name='Mission']") is not None
    )
    assert tree.find(".//ForceFailure[@name='Not found here']") is not None
    models = {e.get("ID"): e for e in document.find("TreeNodesModel")}
    for info in walk(root):
        if info.kind == "leaf":
            model = models[info.type_name]
            inputs = {p.get("name") for p in model if p.tag in ("input_port", "inout_port")}
            outputs = {p.get("name") for p in model if p.tag in ("output_port", "inout_port")}
            assert inputs == set(info.reads) and outputs == set(info.writes), info.type_name
            instance = tree.find(f".//*[@name='{info.node.name}']")
            assert instance.tag == info.type_name
            for key in {*info.reads, *info.writes}:
                assert instance.get(key) == "{" + key + "}"


@pytest.mark.parametrize(("fmt", "magic"), [("png", b"\x89PNG"), ("svg", b"<svg")])
def test_graphviz_images(tmp_path: Path, fmt: str, magic: bytes) -> None:
    assert shutil.which("dot"), "graphviz is part of the set-up (scripts/setup.sh)"
    path = tmp_path / f"tree.{fmt}"
    assert main(["tree", "show", "--format", fmt, "--out", str(path)]) == 0
    assert magic in path.read_bytes()[:400]


def test_binary_formats_need_an_output_file(capsys) -> None:
    assert main(["tree", "show", "--format", "png"]) == 2
    assert "give --out FILE" in capsys.readouterr().err


def test_recording_round_trip(recorded) -> None:
    out, mission, extra = recorded
    report = extra["report"]
    assert report.success
    recording = read_recording(out / "run.jsonl")
    assert [n["name"] for n in recording.header["tree"]] == [
        i.node.name for i in walk(mission.root)
    ]
    final = recording.state_at(len(recording.ticks) - 1)
    assert final["statuses"]["NavA3"] == "SUCCESS" and final["statuses"]["Approach"] == "SUCCESS"
    assert final["blackboard"]["goal"]["target_object"] == report.target_object
    calls = [c for t in recording.ticks for c in t.get("model_calls", [])]
    assert len(calls) == report.model_calls and all(c["reply"] or c["error"] for c in calls)
    # Live sensing's virtual scans ride along (under ideal the sim robot does not match them).
    scans = [t["sensing"] for t in recording.ticks if "scan" in t.get("sensing", {})]
    assert len(scans) > 10 and all("match" not in s for s in scans)
    scan = next(
        t["blackboard"]["scan"] for t in recording.ticks if t.get("blackboard", {}).get("scan")
    )
    assert all((out / v["frame"]["rgb"]["image"]).is_file() for v in scan)
    poses = [t["pose"] for t in recording.ticks if "pose" in t]
    assert poses[0][:2] == pytest.approx([TEA_ROOM_DOOR.x, TEA_ROOM_DOOR.y], abs=0.01)
    assert recording.end["report"]["success"] is True


def test_replay_steps_to_model_calls_and_failures(recorded, capsys) -> None:
    out, _, _ = recorded
    assert main(["replay", str(out / "run.jsonl"), "--keys", "f m e q"]) == 0
    text = capsys.readouterr().out
    assert "model call offline.infer_goal" in text and "model call sim-perception.point" in text
    assert "x UsePlannedPoint" in text  # the first failure: no planned point yet
    # The outcome is never shown without what pointed: here the simulator's masks.
    assert "perception SIMULATED" in text.splitlines()[0]
    assert text.rstrip().splitlines()[-1].startswith("end: SUCCESS (perception SIMULATED")
    assert main(["replay", str(out / "missing.jsonl")]) == 2


def test_live_view_redraws_with_statuses_and_values(recorded) -> None:
    live = recorded[2]["live"]
    frames = live.split(CLEAR)[1:]
    assert len(frames) > 5
    assert "⏵" in live and "✔" in live
    assert "target    'coffee machine'" in frames[-1] and "region    Tea Room" in frames[-1]


def test_redaction() -> None:
    text = (
        'key sk-abcdefghijklmnop, header "Authorization: Bearer abc.def-123456", api_key: hunter22'
    )
    clean = redact(text, secrets=("hunter22",))
    assert "sk-abc" not in clean and "abc.def" not in clean and "hunter22" not in clean
    assert clean.count("[REDACTED]") == 3


def test_report_loads_in_headless_chromium_with_every_image(tmp_path: Path) -> None:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    assert browser, "chromium is part of the set-up (scripts/setup.sh)"
    out = tmp_path / "report"
    assert _short_run("--report", str(out)) == 0
    page = out / "index.html"
    text = page.read_text()
    images = len(re.findall(r"<img ", text))
    assert images >= 7  # the global view and at least one 6-view scan
    assert "SIMULATED perception" in text and "Model calls (" in text and "<svg" in text
    result = subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    dom = result.stdout
    assert f'data-images="{images}"' in dom and 'data-images-broken="0"' in dom, dom[-500:]
    console = [
        line for line in result.stderr.splitlines() if ":CONSOLE(" in line or "Uncaught" in line
    ]
    assert console == [], console
    assert json.loads((out / "run.jsonl").read_text().splitlines()[0])["type"] == "header"


def test_rerun_recording_of_a_run(tmp_path: Path) -> None:
    pytest.importorskip("rerun", reason="the rerun extra is not installed")
    path = tmp_path / "run.rrd"
    assert _short_run("--rerun", str(path)) == 0
    data = path.read_bytes()
    assert data[:4] == b"RRF2" and len(data) > 100_000  # rerun's file magic; frames inside
    # rerun's own reader finds the perception label (a simulated run must read as one).
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")  # the sdk's CLI
    printed = subprocess.run(
        [rerun, "rrd", "print", "-vvv", str(path)], capture_output=True, text=True
    )
    assert printed.returncode == 0, printed.stderr[-1000:]
    assert "/perception" in printed.stdout
    assert "SIMULATED perception: the pointer reads" in printed.stdout
