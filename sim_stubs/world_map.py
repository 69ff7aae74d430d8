"""A world's top-down views: occupancy grid, rendered top-down image, annotated view."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nava3_bt.mapping.annotate import LabelledRegion, annotate_global_view
from nava3_bt.mapping.grid import GridFrame, OccupancyGrid
from nava3_bt.mapping.map_directory import MapBundle
from nava3_bt.mapping.raycast_views import occupancy_from_scene, polygon_mask, render_topdown
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.world import World


@dataclass(frozen=True)
class MapSettings:
    resolution: float = 0.05  # occupancy grid, m per cell
    image_resolution: float = 0.02  # top-down and annotated images, m per pixel
    band: tuple[float, float] = (0.05, 1.2)  # heights that block the robot, m
    margin: float = 0.5  # m of unknown border around the building


def labelled_regions(world: World) -> list[LabelledRegion]:
    """Room-level and finer regions of a world, in the order the world declares them."""
    out: list[LabelledRegion] = []
    for area in world.areas:
        out.append(LabelledRegion(label=area.label, polygon=area.polygon, level="room"))
        out.extend(
            LabelledRegion(label=r.label, polygon=r.polygon, level="region", room=area.label)
            for r in area.regions
        )
    return out


def known_polygons(world: World) -> list[tuple[tuple[float, float], ...]]:
    """Where the map is known: the rooms and the walls around them."""
    polygons = [area.polygon for area in world.areas]
    for wall in world.walls:
        for _, box in wall.pieces():
            polygons.append(tuple(box.footprint().exterior.coords)[:-1])
    return polygons


def occupancy_grid(
    world: World,
    geometry: SceneGeometry,
    resolution: float,
    band: tuple[float, float],
    margin: float = 0.5,
) -> OccupancyGrid:
    frame = GridFrame.covering(world.bounds(margin=margin), resolution)
    known = polygon_mask(frame, known_polygons(world))
    return occupancy_from_scene(geometry.scene, frame, band, known=known)


def build_map(
    world: World, settings: MapSettings | None = None, geometry: SceneGeometry | None = None
) -> MapBundle:
    """Everything `nava3 sim map` writes, computed from the world's own geometry."""
    settings = settings or MapSettings()
    if geometry is None or any(inst.category == "ceiling" for inst in geometry.instances):
        geometry = SceneGeometry(world, include_ceiling=False)
    grid = occupancy_grid(world, geometry, settings.resolution, settings.band, settings.margin)
    image_frame = GridFrame.covering(
        world.bounds(margin=settings.margin), settings.image_resolution
    )
    colors = np.vstack([geometry.albedo[geometry.instance_of_geometry[:-1]], [[1.0, 1.0, 1.0]]])
    top = max([world.wall_height] + [w.height for w in world.walls]) + 0.5
    known = polygon_mask(image_frame, known_polygons(world))
    topdown = render_topdown(
        geometry.scene, image_frame, colors, z_top=top, shade_height=world.wall_height, known=known
    )
    regions = labelled_regions(world)
    annotated = annotate_global_view(topdown, image_frame, regions)
    return MapBundle(
        grid=grid,
        topdown=topdown,
        annotated=annotated,
        image_frame=image_frame,
        regions=regions,
        source=f"sim:{world.name}",
        extra={"band": list(settings.band), "world": world.source},
    )
