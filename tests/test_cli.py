"""`nava3 sim render|map|worlds`: files a person can look at, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np

from nava3_bt.cli import main


def test_render_writes_images_and_frame_json(tmp_path: Path, capsys) -> None:
    out = tmp_path / "render"
    assert (
        main(["sim", "render", "--world", "office", "--pose", "13.2,9.3,90", "--out", str(out)])
        == 0
    )
    assert "SIMULATED" in capsys.readouterr().out
    for name in ("rgb.png", "depth.png", "instances.png"):
        image = cv2.imread(str(out / name))
        assert image is not None and image.shape == (480, 640, 3), name
    frame = json.loads((out / "frame.json").read_text())
    assert frame["note"].startswith("SIMULATED")
    assert frame["intrinsics"] == {
        "width": 640,
        "height": 480,
        "fx": 606.0,
        "fy": 606.0,
        "cx": 335.0,
        "cy": 239.0,
    }
    assert frame["location"] == "right side of the tea room"
    visible = {entry["id"] for entry in frame["instances"]}
    assert "coffee_machine" in visible  # it stands on the counter 1.3 m ahead
    ids = np.load(out / "instances.npy")
    depth = np.load(out / "depth.npy")
    assert ids.shape == depth.shape == (480, 640)


def test_map_writes_a_map_directory(tmp_path: Path, capsys) -> None:
    out = tmp_path / "map"
    assert main(["sim", "map", "--world", "ithor:FloorPlan1", "--out", str(out)]) == 0
    assert "map of ithor:FloorPlan1" in capsys.readouterr().out
    assert (out / "annotated.png").is_file() and (out / "occupancy.npy").is_file()


def test_worlds_lists_builtin_and_ithor(capsys) -> None:
    assert main(["sim", "worlds"]) == 0
    out = capsys.readouterr().out
    assert "office" in out and "ithor:FloorPlan1" in out


def test_user_errors_are_one_line_without_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nareas: [\n")
    cases = [
        (
            ["sim", "render", "--world", str(bad), "--pose", "1,1,0", "--out", str(tmp_path / "o")],
            "malformed YAML",
        ),
        (
            ["sim", "render", "--pose", "99,99,0", "--out", str(tmp_path / "o")],
            "outside every area",
        ),
        (
            ["sim", "map", "--world", "nowhere", "--out", str(tmp_path / "o")],
            "unknown world 'nowhere'",
        ),
    ]
    for argv, expected in cases:
        result = subprocess.run(
            [sys.executable, "-m", "nava3_bt.cli", *argv], capture_output=True, text=True
        )
        assert result.returncode == 2
        assert "Traceback" not in result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("nava3: error:") and expected in lines[0]
