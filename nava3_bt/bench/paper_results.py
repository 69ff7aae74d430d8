"""The NavA3 paper's published numbers (Tables 1 and 2): REAL-WORLD results of the authors'
robot in their building with GPT-4o and NaviAfford. Shown beside ours for orientation only;
they are not the same experiment. (NE in metres, SR as a fraction.)"""

from __future__ import annotations

PAPER_SCENES = ("Meeting Room A", "Meeting Room B", "Tea Room", "Workstation", "Balcony")

# (variant whose rows they sit beside, label, {scene: (NE, SR)})
PAPER_ROWS: tuple[tuple[str, str, dict[str, tuple[float, float]]], ...] = (
    (
        "full",
        "NavA3, paper Table 1 (real world)",
        {
            "Meeting Room A": (1.23, 0.72),
            "Meeting Room B": (1.45, 0.64),
            "Tea Room": (1.89, 0.60),
            "Workstation": (1.56, 0.76),
            "Balcony": (1.34, 0.60),
        },
    ),
    (
        "no-map",
        "NavA3 w/o map, paper Table 2 (real world)",
        {"Tea Room": (4.13, 0.32), "Workstation": (5.88, 0.40)},
    ),
    (
        "no-annotation",
        "NavA3 w/o annotation, paper Table 2 (real world)",
        {"Tea Room": (3.32, 0.36), "Workstation": (2.78, 0.44)},
    ),
    (
        "no-room-annotation",
        "NavA3 w/o room-level annotation, paper Table 2 (real world)",
        {"Tea Room": (3.21, 0.36), "Workstation": (3.01, 0.40)},
    ),
)
