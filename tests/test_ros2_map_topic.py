"""`nava3 map build --from-topic /map`: the office map published by a separate process on DDS
(loopback, transient local, as map_server does) before the command subscribes, received and
written as a MAPDIR. Domains 96..98 are this file's own.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra is not installed")

from nava3_bt.errors import MapError
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN
from nava3_bt.mapping.map_directory import read_map_directory
from nava3_bt.ros2.map_topic import grid_from_message
from nava3_bt.ros2.messages import message_types
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

PUBLISHER = textwrap.dedent(
    """
    import math, sys
    import numpy as np
    from nava3_bt.ros2 import dds
    from nava3_bt.ros2.messages import message_types
    from nava3_bt.ros2.settings import MAP_QOS, TopicSettings

    grid_file, domain, yaw = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    saved = np.load(grid_file)
    types = message_types()
    endpoints = dds.TopicEndpoints(domain, "lo")
    writer = endpoints.writer(TopicSettings("/map", MAP_QOS), types["nav_msgs/msg/OccupancyGrid"])
    message = types.new("nav_msgs/msg/OccupancyGrid")
    message.header.frame_id = "map"
    info = message.info
    info.height, info.width = saved["data"].shape
    info.resolution = float(saved["resolution"])
    info.origin.position.x, info.origin.position.y = saved["origin"]
    info.origin.orientation.z, info.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    message.data = np.ascontiguousarray(saved["data"], dtype=np.int8).tobytes()
    writer.write(message)
    print("published", flush=True)
    sys.stdin.read()  # hold the writer (and its transient-local sample) until told to go
    endpoints.close()
    """
)


@pytest.fixture(scope="module")
def office(tmp_path_factory) -> tuple[Path, object]:
    grid = build_map(load_world("office")).grid
    path = tmp_path_factory.mktemp("grid") / "office.npz"
    origin = (grid.frame.origin_x, grid.frame.origin_y)
    np.savez(path, data=grid.data, resolution=grid.frame.resolution, origin=origin)
    return path, grid


def _publish(grid_file: Path, domain: int, yaw: float = 0.0) -> subprocess.Popen:
    publisher = subprocess.Popen(
        [sys.executable, "-c", PUBLISHER, str(grid_file), str(domain), str(yaw)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert publisher.stdout.readline().strip() == "published"  # written before we subscribe
    return publisher


def _stop(publisher: subprocess.Popen) -> None:
    publisher.stdin.close()
    publisher.wait(timeout=10)


def _build(out: Path, domain: int, *extra: str) -> subprocess.CompletedProcess:
    topic = ["--from-topic", "/map", "--domain-id", str(domain), "--network-interface", "lo"]
    return subprocess.run(
        [sys.executable, "-m", "nava3_bt.cli", "map", "build", *topic, "--out", str(out), *extra],
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_a_latched_map_is_received_and_written_cell_for_cell(office, tmp_path: Path) -> None:
    grid_file, grid = office
    publisher = _publish(grid_file, 96)
    try:
        time.sleep(0.5)  # the map sits in the writer's history: the reader comes later
        done = _build(tmp_path / "mapdir", 96, "--timeout", "10")
    finally:
        _stop(publisher)
    assert done.returncode == 0, done.stderr
    bundle = read_map_directory(tmp_path / "mapdir")
    assert bundle.grid.data.dtype == np.int8
    np.testing.assert_array_equal(bundle.grid.data, grid.data)
    assert bundle.grid.frame == grid.frame  # origin, 0.05 m (not float32's 0.0500000007)
    assert set(np.unique(bundle.grid.data)) == {UNKNOWN, FREE, OCCUPIED}
    assert bundle.extra["nava3"]["source"] == "ros2:/map"
    assert bundle.extra["nava3"]["ros_topic"]["frame_id"] == "map"
    # the top-down view is the grid drawn north-up, as from a map.yaml
    assert bundle.topdown.shape[:2] == grid.data.shape


def test_nothing_published_is_one_line_within_the_timeout(tmp_path: Path) -> None:
    began = time.monotonic()
    done = _build(tmp_path / "mapdir", 97, "--timeout", "1.5")
    elapsed = time.monotonic() - began
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert lines[-1].startswith(
        "nava3: error: no map on /map within 1.5 s (DDS domain 97 on lo)"
    ), lines
    assert "Traceback" not in done.stderr and sum("error" in x for x in lines) == 1
    assert elapsed < 1.5 + 8.0  # interpreter start and DDS set-up included
    assert not (tmp_path / "mapdir").exists()


def test_a_missing_network_interface_is_one_line(tmp_path: Path) -> None:
    command = ["map", "build", "--from-topic", "/map", "--domain-id", "97"]
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            *command,
            "--network-interface",
            "nope0",
            "--out",
            "m",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "nava3: error: cannot start DDS on domain 97 with network interface nope0" in done.stderr


def test_a_rotated_origin_is_refused(office, tmp_path: Path) -> None:
    grid_file, _ = office
    publisher = _publish(grid_file, 98, yaw=math.radians(30.0))
    try:
        done = _build(tmp_path / "mapdir", 98)
    finally:
        _stop(publisher)
    assert done.returncode == 2
    assert "the map's origin is rotated (yaw 30.00 deg)" in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "mapdir").exists()


def _message(values: list[int], width: int) -> object:
    message = message_types().new("nav_msgs/msg/OccupancyGrid")
    message.info.width, message.info.height = width, len(values) // width
    message.info.resolution = 0.1
    message.info.origin.orientation.w = 1.0
    message.data = np.array(values, dtype=np.int8).tobytes()
    return message


def test_probabilities_are_read_with_map_servers_thresholds() -> None:
    grid, details = grid_from_message(_message([-1, 0, 19, 20, 65, 66, 100, 50], 4), "/map")
    # row 0 is the lowest y in both conventions: no flip
    assert grid.data.tolist() == [[-1, 0, 0, -1], [-1, 100, 100, -1]]
    assert details["cells_in_between"] == 3


@pytest.mark.parametrize(
    ("values", "width", "problem"),
    [
        ([0, 101], 2, "cell values outside -1..100"),
        ([0, 0, 0], 2, "3 cells for a 2 x 1 map"),
        ([], 0, "an empty or broken map"),
    ],
)
def test_broken_maps_are_refused(values: list[int], width: int, problem: str) -> None:
    message = _message(values, width) if width else _message([0], 1)
    if not width:
        message.info.width = 0
    if problem.startswith("3 cells"):
        message.info.height = 1
    with pytest.raises(MapError, match=problem):
        grid_from_message(message, "/map")
