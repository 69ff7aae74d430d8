"""The place an instruction puts its target in (models/named_place.py), on the office's labels."""

from __future__ import annotations

import pytest

from nava3_bt.models.interfaces import RegionOption
from nava3_bt.models.named_place import named_place

SQUARE = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
REGIONS = [
    RegionOption("Tea Room", "room", SQUARE),
    RegionOption("left side of the tea room", "region", SQUARE, "Tea Room"),
    RegionOption("Corridor", "room", SQUARE),
    RegionOption("Workstation", "room", SQUARE),
    RegionOption("corridor side of the workstation", "region", SQUARE, "Workstation"),
    RegionOption("Meeting Room A", "room", SQUARE),
    RegionOption("Meeting Room B", "room", SQUARE),
]


@pytest.mark.parametrize(
    ("instruction", "place"),
    [
        ("Fetch the mug sitting in the tea room", "Tea Room"),
        ("the kettle on the left side of the tea room, please", "left side of the tea room"),
        # "Corridor" and "Workstation" are words of the region's name, not places besides.
        (
            "My stapler is on the corridor side of the workstation",
            "corridor side of the workstation",
        ),
        ("I forgot my charger in meeting room B", "Meeting Room B"),
        ("I want a cup of coffee", ""),  # no place named: anywhere
        ("Not the printer in the corridor, the other one", ""),  # where it is not
        ("The tea room kettle isn't working", ""),
        ("Move the chairs from meeting room A to meeting room B", ""),  # two places apart
    ],
)
def test_the_place_named_is_the_one_region_the_target_is_put_in(instruction, place) -> None:
    assert named_place(instruction, REGIONS) == place
