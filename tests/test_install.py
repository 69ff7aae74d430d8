"""What the installation must look like for the drivers to coexist."""

from __future__ import annotations

from importlib import metadata


def test_exactly_one_opencv_wheel_is_installed() -> None:
    # unitree-sdk2py-dimos declares opencv-python; with opencv-python-headless beside it both
    # would own cv2/ and whichever was installed last would win, half-overwritten.
    names = {dist.metadata["Name"].lower() for dist in metadata.distributions()}
    opencv = sorted(n for n in names if n.startswith("opencv-"))
    assert opencv == ["opencv-python-headless"], opencv
