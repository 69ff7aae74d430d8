"""Maps of real buildings: synthetic scans of the office (y-up, millimetres, noisy) against
the world's own grid, ROS maps, region files, bad input, the odometry-to-map transform."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import ndimage

from nava3_bt.cli import main
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from nava3_bt.mapping.map_directory import read_map_directory, write_map_directory
from nava3_bt.mapping.scan_to_map import ScanSettings, scan_to_bundle
from nava3_bt.sim_stubs.synthetic_scan import sample_world_scan, write_glb, write_scan
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

REGIONS = """\
frame: map
rooms:
  - label: Tea Room
    polygon: {min: [7.5, 6.4], max: [15.5, 11.0]}
    regions:
      - {label: left side of the tea room, polygon: {min: [7.5, 6.4], max: [11.5, 11.0]}}
  - label: Corridor
    polygon: [[0.0, 4.6], [26.0, 4.6], [26.0, 6.4], [0.0, 6.4]]
"""


@pytest.fixture(scope="module")
def office():
    world = load_world("office")
    return world, build_map(world).grid


@pytest.fixture(scope="module")
def scan_file(tmp_path_factory, office) -> Path:
    world, _ = office
    xyz, rgb = sample_world_scan(world, points=2_000_000, seed=3, up="y", units="mm")
    path = tmp_path_factory.mktemp("scan") / "office_scan.ply"
    write_scan(path, xyz, rgb)
    return path


def _on(reference: OccupancyGrid, grid: OccupancyGrid) -> np.ndarray:
    """`grid` sampled at `reference`'s cell centres (-1 outside)."""
    xs, ys = reference.frame.cell_centers()
    cols = np.floor((xs - grid.frame.origin_x) / grid.frame.resolution).astype(int)
    rows = np.floor((ys - grid.frame.origin_y) / grid.frame.resolution).astype(int)
    inside = (rows >= 0) & (rows < grid.frame.height) & (cols >= 0) & (cols < grid.frame.width)
    out = np.full(reference.data.shape, -1, dtype=np.int8)
    out[inside] = grid.data[rows[inside], cols[inside]]
    return out


def agreement(reference: OccupancyGrid, grid: OccupancyGrid, value: int) -> tuple[float, float]:
    """(strict IoU of the `value` cells, the same with one cell of tolerance at boundaries)."""
    a, b = reference.data == value, _on(reference, grid) == value
    strict = (a & b).sum() / (a | b).sum()
    ring = np.ones((3, 3), bool)
    matched = (a & ndimage.binary_dilation(b, ring)).sum() + (
        b & ndimage.binary_dilation(a, ring)
    ).sum()
    return float(strict), float(matched / (a.sum() + b.sum()))


def test_a_y_up_millimetre_scan_becomes_the_worlds_grid(scan_file: Path, office) -> None:
    world, reference = office
    bundle, report = scan_to_bundle(scan_file, [], ScanSettings())
    assert (report.up_axis, report.units) == ("y", "mm")
    assert report.floor_normal_deg < 1.0 and report.floor_inliers > 10_000
    strict, tolerant = agreement(reference, bundle.grid, OCCUPIED)
    # A scan marks every cell a surface touches; the sim's grid only cells whose centre lies
    # inside a solid, so walls come out one cell thicker: hence both figures.
    assert tolerant >= 0.9 and strict >= 0.5, (strict, tolerant)
    free_strict, _ = agreement(reference, bundle.grid, FREE)
    assert free_strict >= 0.8
    # Not mirrored: the balcony (east) is free floor, the printer cabinet (west) occupied.
    assert bundle.grid.value_at(29.0, 4.0) == FREE
    assert (
        bundle.grid.value_at(*world.solid("storage_shelf").footprint().centroid.coords[0])
        == OCCUPIED
    )


def test_z_up_metres_and_a_tilted_floor(tmp_path: Path, office) -> None:
    world, reference = office
    xyz, rgb = sample_world_scan(world, points=1_500_000, seed=5, up="z", units="m")
    tilt = math.radians(2.0)  # a scanner's gravity estimate off by 2 degrees
    rotation = np.array(
        [[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt), math.cos(tilt)]]
    )
    xyz = xyz @ rotation.T + np.array([0.0, 0.0, 0.8])  # and the floor 0.8 m below the origin
    path = tmp_path / "tilted.pcd"
    write_scan(path, xyz, rgb)
    bundle, report = scan_to_bundle(path, [], ScanSettings())
    assert (report.up_axis, report.units) == ("z", "m")
    assert report.floor_normal_deg == pytest.approx(2.0, abs=0.3)
    _, tolerant = agreement(reference, bundle.grid, OCCUPIED)
    assert tolerant >= 0.85


def test_map_build_writes_a_mapdir_with_regions(scan_file: Path, tmp_path: Path, capsys) -> None:
    regions = tmp_path / "regions.yaml"
    regions.write_text(REGIONS)
    out = tmp_path / "map"
    assert main(["map", "build", str(scan_file), "--regions", str(regions), "--out", str(out)]) == 0
    meta = read_map_directory(out).extra
    assert meta["nava3"]["up_axis"] == "y" and meta["nava3"]["units"] == "mm"
    assert meta["nava3"]["source"] == str(scan_file)
    labels = [r["label"] for r in yaml.safe_load((out / "regions.yaml").read_text())["rooms"]]
    assert labels == ["Tea Room", "Corridor"]
    for name in ("annotated.png", "topdown.png", "occupancy.png"):
        assert (out / name).stat().st_size > 1000
    assert "map: load" in capsys.readouterr().err  # progress, step by step
    assert main(["map", "show", str(out)]) == 0
    assert (out / "annotated_grid.png").exists()


def test_ros_map_round_trip(tmp_path: Path, office) -> None:
    world, reference = office
    sim_dir = tmp_path / "sim"
    write_map_directory(sim_dir, build_map(world))
    out = tmp_path / "from_ros"
    assert main(["map", "build", str(sim_dir / "map.yaml"), "--out", str(out)]) == 0
    grid = read_map_directory(out).grid
    assert np.array_equal(grid.data, reference.data)
    assert (grid.frame.origin_x, grid.frame.origin_y) == pytest.approx(
        (reference.frame.origin_x, reference.frame.origin_y)
    )
    # negate: 1 reads the image the other way round, as map_server does.
    meta = yaml.safe_load((sim_dir / "map.yaml").read_text())
    import cv2

    image = cv2.imread(str(sim_dir / "occupancy.png"), cv2.IMREAD_GRAYSCALE)
    cv2.imwrite(str(sim_dir / "negated.png"), 255 - image)
    meta.update(image="negated.png", negate=1)
    (sim_dir / "negated.yaml").write_text(yaml.safe_dump(meta))
    out2 = tmp_path / "negated"
    assert main(["map", "build", str(sim_dir / "negated.yaml"), "--out", str(out2)]) == 0
    assert np.array_equal(read_map_directory(out2).grid.data, reference.data)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ("max: [15.5, 11.0]}\n    regions", "max: [95.5, 11.0]}\n    regions"),
            "lies outside the map",
        ),
        (("label: Corridor", "label: tea room"), "label 'tea room' is used twice"),
        (("max: [11.5, 11.0]}}", "max: [17.5, 11.0]}}"), "reaches outside its room 'Tea Room'"),
        (("frame: map", "frame: odom"), "regions must be in the map frame"),
        (
            ("[[0.0, 4.6], [26.0, 4.6], [26.0, 6.4], [0.0, 6.4]]", "[[0.0, 4.6], [26.0, 4.6]]"),
            "expected a polygon",
        ),
    ],
)
def test_region_mistakes_are_named(tmp_path: Path, change, message, capsys) -> None:
    regions = tmp_path / "regions.yaml"
    regions.write_text(REGIONS.replace(*change))
    sim_dir = tmp_path / "sim"
    write_map_directory(sim_dir, build_map(load_world("office")))
    assert (
        main(
            [
                "map",
                "build",
                str(sim_dir / "map.yaml"),
                "--regions",
                str(regions),
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 2
    )
    errors = [
        line for line in capsys.readouterr().err.splitlines() if line.startswith("nava3: error")
    ]
    assert len(errors) == 1 and message in errors[0], errors


def test_a_region_drawn_outside_the_building_has_no_free_floor(tmp_path: Path, capsys) -> None:
    regions = tmp_path / "regions.yaml"
    regions.write_text(
        "rooms:\n  - {label: outside, polygon: {min: [1.0, -0.5], max: [3.0, -0.1]}}\n"
    )
    sim_dir = tmp_path / "sim"
    write_map_directory(sim_dir, build_map(load_world("office")))
    assert (
        main(
            [
                "map",
                "build",
                str(sim_dir / "map.yaml"),
                "--regions",
                str(regions),
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 2
    )
    assert "covers no free floor" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "name", "message"),
    [
        (b"", "empty.ply", "no points could be read"),
        (b"this is not a point cloud\n", "garbage.ply", "no points could be read"),
        (None, "missing.ply", "no such scan file"),
        (b"hello", "notes.txt", "not a scan"),
    ],
)
def test_bad_scans_exit_2_with_one_line(tmp_path: Path, content, name, message, capsys) -> None:
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    assert main(["map", "build", str(path), "--out", str(tmp_path / "o")]) == 2
    errors = [
        line for line in capsys.readouterr().err.splitlines() if line.startswith("nava3: error")
    ]
    assert len(errors) == 1 and message in errors[0], errors


def test_a_scan_without_a_floor_is_refused(tmp_path: Path, capsys) -> None:
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(50_000, 3))
    sphere = (
        2.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    )  # a ball, no floor
    path = tmp_path / "ball.ply"
    write_scan(path, sphere, np.full_like(sphere, 0.5))
    assert main(["map", "build", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "no floor plane found" in capsys.readouterr().err


@pytest.mark.realtime
def test_odometry_is_placed_in_the_map_by_the_profile_origin() -> None:
    """map_from_odom: a driver whose odometry starts at (2, 3) facing +y reports map poses."""
    import can

    from nava3_bt.drivers.realman_can import RealManCanBase
    from nava3_bt.sim_stubs.agilex_can_peer import AgileXBasePeer
    from tests.driver_rig import FloorRig, hold, wait_for

    origin = Pose2D(2.0, 3.0, math.pi / 2)
    with FloorRig() as rig:
        peer_bus = can.Bus(interface="virtual", channel="maps-frame")
        host_bus = can.Bus(interface="virtual", channel="maps-frame")
        peer = AgileXBasePeer(bus=peer_bus, base=rig.base, lock=rig.lock, track_width=0.5)
        driver = RealManCanBase(bus=host_bus, track_width=0.5, odom_origin=origin)
        try:
            assert wait_for(lambda: driver.health().ok)
            assert driver.pose() == origin
            hold(1.0, lambda: driver.set_velocity(0.4, 0.0))
            driver.stop()
            assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
            time.sleep(0.1)  # the last odometry frames
            time_travelled = rig.base.true_pose().x - 10.0  # the sim base drove along its +x
            pose = driver.pose()
            # Odometry +x is the map's +y here.
            assert pose.x == pytest.approx(2.0, abs=0.02)
            assert pose.y == pytest.approx(3.0 + time_travelled, abs=0.02)
            assert pose.yaw == pytest.approx(math.pi / 2, abs=0.02)
        finally:
            driver.close()
            peer.close()
            host_bus.shutdown()
            peer_bus.shutdown()


@pytest.mark.parametrize("suffix", [".obj", ".glb"])
def test_meshes_are_sampled_over_their_surfaces(tmp_path: Path, suffix: str) -> None:
    """A meshed scan (Polycam/Scaniverse export style): a 6 m x 4 m room with a table, y-up."""
    import open3d as o3d

    def box(x0, y0, z0, x1, y1, z1):  # in the robot's z-up frame, turned y-up below
        mesh = o3d.geometry.TriangleMesh.create_box(x1 - x0, y1 - y0, z1 - z0)
        mesh.translate((x0, y0, z0))
        return mesh

    parts = [
        box(0, 0, -0.02, 6, 4, 0),  # floor
        box(0, 0, 2.5, 6, 4, 2.52),  # ceiling
        box(-0.1, 0, 0, 0, 4, 2.5),
        box(6, 0, 0, 6.1, 4, 2.5),
        box(0, -0.1, 0, 6, 0, 2.5),
        box(0, 4, 0, 6, 4.1, 2.5),
        box(2.5, 1.5, 0, 3.5, 2.5, 0.75),  # a table, solid to the floor
    ]
    room = parts[0]
    for part in parts[1:]:
        room += part
    vertices = np.asarray(room.vertices)
    room.vertices = o3d.utility.Vector3dVector(
        np.column_stack([vertices[:, 0], vertices[:, 2], -vertices[:, 1]])
    )
    room.compute_vertex_normals()
    path = tmp_path / f"room{suffix}"
    if suffix == ".glb":
        write_glb(path, np.asarray(room.vertices), np.asarray(room.triangles))
    else:
        assert o3d.io.write_triangle_mesh(str(path), room)
    bundle, report = scan_to_bundle(path, [], ScanSettings())
    assert (report.up_axis, report.units) == ("y", "m")
    grid = bundle.grid
    assert grid.value_at(1.0, 1.0) == FREE and grid.value_at(3.0, 2.0) == OCCUPIED  # floor, table
    assert grid.value_at(6.05, 2.0) == OCCUPIED and grid.value_at(1.0, 3.5) == FREE  # wall, corner
