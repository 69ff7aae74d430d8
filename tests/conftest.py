"""Shared fixtures: small worlds written by the tests themselves."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_file import load_world_file

ROOM_YAML = """\
name: test_room
areas:
  - id: room
    label: Test Room
    polygon: {min: [0.0, 0.0], max: [6.0, 4.0]}
    regions:
      - {label: west half of the test room, polygon: {min: [0.0, 0.0], max: [3.0, 4.0]}}
      - {label: east half of the test room, polygon: {min: [3.0, 0.0], max: [6.0, 4.0]}}
walls:
  - {id: south, from: [0.0, 0.0], to: [6.0, 0.0]}
  - {id: east, from: [6.0, 0.0], to: [6.0, 4.0], windows: [{at: 2.0, width: 1.0}]}
  - {id: north, from: [6.0, 4.0], to: [0.0, 4.0]}
  - {id: west, from: [0.0, 4.0], to: [0.0, 0.0], doors: [{at: 2.0, width: 1.0}]}
furniture:
  - {id: crate, category: crate, pose: [4.0, 2.0, 0], size: [1.0, 1.0, 1.5], color: red}
objects:
  - {id: mug, category: cup, shape: cylinder, pose: [4.0, 2.0, 0], z: 1.5, size: [0.1, 0.1, 0.12], color: white}
spawn_areas:
  - {label: west floor, polygon: {min: [0.5, 0.5], max: [2.5, 3.5]}}
"""


@pytest.fixture
def write_world(tmp_path: Path) -> Callable[[str], Path]:
    """Write YAML text to a world file in tmp_path and return its path."""

    def write(text: str, name: str = "world.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


@pytest.fixture
def room_world(write_world: Callable[[str], Path]) -> World:
    """A 6 m x 4 m walled room with a 1 m crate at (4, 2) and a mug on top of it."""
    return load_world_file(write_world(ROOM_YAML))
