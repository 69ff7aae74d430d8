"""Region lookup: which room and which finer region a point is in."""

from nava3_bt.sim_stubs.world_file import load_world


def test_points_fall_in_the_right_room_and_region() -> None:
    world = load_world("office")
    cases = {
        (9.0, 8.0): ("Tea Room", "left side of the tea room"),
        (13.5, 9.0): ("Tea Room", "right side of the tea room"),
        (3.0, 1.0): ("Workstation", "window side of the workstation"),
        (29.0, 7.0): ("Balcony", "north end of the balcony"),
        (10.0, 5.5): ("Corridor", None),
        (16.0, 3.0): ("Reception", None),
    }
    for (x, y), (area, region) in cases.items():
        location = world.locate(x, y)
        assert location.area is not None and location.area.label == area, (x, y)
        assert (location.region.label if location.region else None) == region, (x, y)


def test_points_outside_the_building_have_no_location() -> None:
    world = load_world("office")
    location = world.locate(29.0, 0.5)  # beside the balcony, outside the building
    assert location.area is None and location.label is None


def test_location_label_prefers_the_finer_region() -> None:
    world = load_world("office")
    assert world.locate(9.0, 8.0).label == "left side of the tea room"
    assert world.locate(10.0, 5.5).label == "Corridor"
