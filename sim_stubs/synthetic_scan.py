"""Synthetic 3D scans of a world, shaped like a phone scanner's export: surface samples of
the floor, walls, ceiling and furniture with the world's colours, range noise and stray
points, in the scanner's axes (y-up) and units (mm). Used to test `nava3 map build` against
the world's own occupancy grid."""

from __future__ import annotations

import numpy as np
import open3d as o3d
import shapely

from nava3_bt.sim_stubs.scene import box_mesh, solid_mesh
from nava3_bt.sim_stubs.world import Box, World

UNIT_FACTORS = {"m": 1.0, "cm": 100.0, "mm": 1000.0}


def world_meshes(
    world: World,
) -> list[tuple[o3d.geometry.TriangleMesh, tuple[float, float, float]]]:
    """(mesh, colour) for the floor and ceiling over the building's footprint, walls, solids."""
    x0, y0, x1, y1 = world.footprint.bounds
    top = max([world.wall_height] + [w.height for w in world.walls])
    meshes = [
        (
            box_mesh(Box((x0 + x1) / 2, (y0 + y1) / 2, 0.0, -0.02, (x1 - x0, y1 - y0, 0.02))),
            (0.55, 0.52, 0.48),
        ),
        (
            box_mesh(Box((x0 + x1) / 2, (y0 + y1) / 2, 0.0, top, (x1 - x0, y1 - y0, 0.02))),
            (0.92, 0.92, 0.90),
        ),
    ]
    for wall in world.walls:
        for kind, piece in wall.pieces():
            meshes.append(
                (box_mesh(piece), (0.85, 0.83, 0.80) if kind == "wall" else (0.6, 0.75, 0.9))
            )
    for solid in world.solids:
        meshes.append((solid_mesh(solid), solid.color))
    return meshes


def _sample_surface(
    mesh: o3d.geometry.TriangleMesh, count: int, rng: np.random.Generator
) -> np.ndarray:
    """Uniform samples on a mesh's surface, seeded (open3d's sampler takes no seed)."""
    vertices, triangles = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    areas = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    chosen = rng.choice(len(triangles), size=count, p=areas / areas.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    return a[chosen] + u[:, None] * (b - a)[chosen] + v[:, None] * (c - a)[chosen]


def sample_world_scan(
    world: World,
    *,
    points: int = 400_000,
    noise: float = 0.005,
    outliers: float = 0.002,
    seed: int = 0,
    up: str = "y",
    units: str = "mm",
) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) points in the scanner's frame and units, (N, 3) colours 0..1."""
    rng = np.random.default_rng(seed)
    meshes = world_meshes(world)
    areas = np.array([m.get_surface_area() for m, _ in meshes])
    counts = np.maximum(1, np.round(points * areas / areas.sum()).astype(int))
    chunks, colours = [], []
    for (mesh, colour), count in zip(meshes, counts, strict=True):
        chunks.append(_sample_surface(mesh, int(count), rng))
        colours.append(np.tile(colour, (int(count), 1)))
    xyz, rgb = np.vstack(chunks), np.vstack(colours)
    # A scanner sees floor and ceiling only inside the building, not under the whole bounding box.
    flat = (np.abs(xyz[:, 2]) < 0.03) | (xyz[:, 2] > world.wall_height - 0.03)
    keep = ~flat | shapely.contains_xy(world.footprint.buffer(0.05), xyz[:, 0], xyz[:, 1])
    xyz, rgb = xyz[keep], rgb[keep]
    # Nor the floor under furniture standing on it (the sim's furniture is solid blocks).
    standing = [s.footprint() for s in world.solids if s.box.z < 0.01]
    if standing:
        under = shapely.contains_xy(shapely.union_all(standing), xyz[:, 0], xyz[:, 1])
        hidden = under & (np.abs(xyz[:, 2]) < 0.03)
        xyz, rgb = xyz[~hidden], rgb[~hidden]
    xyz += rng.normal(0.0, noise, xyz.shape)
    strays = int(outliers * len(xyz))
    if strays:
        low, high = xyz.min(axis=0), xyz.max(axis=0)
        xyz = np.vstack([xyz, rng.uniform(low, high, (strays, 3))])
        rgb = np.vstack([rgb, rng.uniform(0, 1, (strays, 3))])
    if up == "y":  # the inverse of REP 103's (x, y, z) -> (x, -z, y)
        xyz = np.column_stack([xyz[:, 0], xyz[:, 2], -xyz[:, 1]])
    return xyz * UNIT_FACTORS[units], rgb


def write_scan(path, xyz: np.ndarray, rgb: np.ndarray) -> None:
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    cloud.colors = o3d.utility.Vector3dVector(np.clip(rgb, 0, 1))
    if not o3d.io.write_point_cloud(str(path), cloud):
        raise OSError(f"cannot write {path}")


def write_glb(path, vertices: np.ndarray, triangles: np.ndarray) -> None:
    """A binary glTF 2.0 mesh (positions + indices), as phone scanners export them.

    open3d's own .glb writer produces files its reader cannot load, so tests write here.
    """
    import json
    import struct

    positions = np.ascontiguousarray(vertices, dtype=np.float32)
    indices = np.ascontiguousarray(triangles, dtype=np.uint32).ravel()
    blob = positions.tobytes() + indices.tobytes()
    document = {
        "asset": {"version": "2.0", "generator": "nava3-bt synthetic_scan"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": positions.nbytes, "target": 34962},
            {
                "buffer": 0,
                "byteOffset": positions.nbytes,
                "byteLength": indices.nbytes,
                "target": 34963,
            },
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": len(positions),
                "type": "VEC3",
                "min": positions.min(axis=0).tolist(),
                "max": positions.max(axis=0).tolist(),
            },
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
    }
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned
    blob += b"\0" * (-len(blob) % 4)
    body = (
        struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + struct.pack("<II", len(blob), 0x004E4942)
        + blob
    )
    with open(path, "wb") as file:
        file.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
