"""A world as ray-castable geometry: one open3d `add_triangles` per piece, ids -> instances."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from nava3_bt.sim_stubs.world import Box, Color, Solid, World

FLOOR_COLOR: Color = (0.72, 0.68, 0.60)
WALL_COLOR: Color = (0.90, 0.88, 0.84)
CEILING_COLOR: Color = (0.95, 0.95, 0.95)
WINDOW_COLOR: Color = (0.62, 0.80, 0.90)
PERSON_COLOR: Color = (0.35, 0.45, 0.62)
SLAB = 0.05  # floor and ceiling thickness (m)


@dataclass(frozen=True)
class Instance:
    """One thing in instance-id images; `index` is its pixel value (0 means nothing hit)."""

    index: int
    id: str
    category: str
    color: Color


class SceneGeometry:
    """The RaycastingScene of a world plus the tables that turn hits into instances."""

    def __init__(self, world: World, include_ceiling: bool = True, people: int = 0) -> None:
        """`people`: instances for that many people, drawn by the renderer where they are
        (they move, so they are not in the ray-casting scene)."""
        self.world = world
        self.scene = o3d.t.geometry.RaycastingScene()
        self.instances: list[Instance] = [Instance(0, "", "nothing", (0.0, 0.0, 0.0))]
        geometry_to_instance: list[int] = []

        def add(
            instance_id: str, category: str, color: Color, meshes: list[o3d.geometry.TriangleMesh]
        ) -> None:
            index = len(self.instances)
            self.instances.append(Instance(index, instance_id, category, color))
            for mesh in meshes:
                geometry_id = self.scene.add_triangles(
                    np.asarray(mesh.vertices, dtype=np.float32),
                    np.asarray(mesh.triangles, dtype=np.uint32),
                )
                # Geometry ids are dense from 0 in insertion order; keep the table aligned.
                assert geometry_id == len(geometry_to_instance)
                geometry_to_instance.append(index)

        x0, y0, x1, y1 = world.bounds(margin=0.5)
        add(
            "floor",
            "floor",
            FLOOR_COLOR,
            [box_mesh(Box((x0 + x1) / 2, (y0 + y1) / 2, 0.0, -SLAB, (x1 - x0, y1 - y0, SLAB)))],
        )
        if include_ceiling:
            top = max([world.wall_height] + [w.height for w in world.walls])
            add(
                "ceiling",
                "ceiling",
                CEILING_COLOR,
                [box_mesh(Box((x0 + x1) / 2, (y0 + y1) / 2, 0.0, top, (x1 - x0, y1 - y0, SLAB)))],
            )
        for wall in world.walls:
            pieces = list(wall.pieces())
            add(wall.id, "wall", WALL_COLOR, [box_mesh(b) for kind, b in pieces if kind == "wall"])
            windows = [b for kind, b in pieces if kind == "window"]
            for k, pane in enumerate(windows):
                add(f"{wall.id}/window{k + 1}", "window", WINDOW_COLOR, [box_mesh(pane)])
        for solid in world.solids:
            add(solid.id, solid.category, solid.color, [solid_mesh(solid)])

        self.person_indices = []
        for k in range(people):
            self.person_indices.append(len(self.instances))
            self.instances.append(
                Instance(len(self.instances), f"person/{k + 1}", "person", PERSON_COLOR)
            )
        self.instance_of_geometry = np.array([*geometry_to_instance, 0], dtype=np.int32)
        self.albedo = np.array([inst.color for inst in self.instances], dtype=np.float32)
        self.index_of_id = {inst.id: inst.index for inst in self.instances if inst.index}

    def instance(self, index: int) -> Instance:
        return self.instances[index]

    def instance_indices(self, geometry_ids: np.ndarray) -> np.ndarray:
        """Map open3d geometry ids (INVALID_ID for misses) to instance indices (0 for misses)."""
        last = len(self.instance_of_geometry) - 1  # the table's final entry is "nothing"
        return np.take(self.instance_of_geometry, np.minimum(geometry_ids, last), axis=0)


def box_mesh(box: Box) -> o3d.geometry.TriangleMesh:
    sx, sy, sz = box.size
    mesh = o3d.geometry.TriangleMesh.create_box(sx, sy, sz)
    mesh.translate((-sx / 2.0, -sy / 2.0, 0.0))
    return _place(mesh, box)


def solid_mesh(solid: Solid) -> o3d.geometry.TriangleMesh:
    box = solid.box
    if solid.shape == "cylinder":
        radius, height = box.size[0] / 2.0, box.size[2]
        mesh = o3d.geometry.TriangleMesh.create_cylinder(
            radius=radius, height=height, resolution=24
        )
        mesh.translate((0.0, 0.0, height / 2.0))
        return _place(mesh, box)
    if solid.shape == "mesh" and solid.mesh is not None:
        mesh = o3d.io.read_triangle_mesh(str(solid.mesh))
        lo, hi = mesh.get_min_bound(), mesh.get_max_bound()
        scale = np.asarray(box.size) / np.maximum(hi - lo, 1e-9)
        vertices = (np.asarray(mesh.vertices) - (lo + hi) / 2.0) * scale
        vertices[:, 2] += box.size[2] / 2.0
        mesh.vertices = o3d.utility.Vector3dVector(vertices)
        return _place(mesh, box)
    return box_mesh(box)


def _place(mesh: o3d.geometry.TriangleMesh, box: Box) -> o3d.geometry.TriangleMesh:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    mesh.rotate(rotation, center=(0.0, 0.0, 0.0))
    mesh.translate((box.x, box.y, box.z))
    return mesh
