"""Driver seams (Base, Camera) and their value types; real drivers live beside them."""

from nava3_bt.drivers.base import Base, BaseHealth
from nava3_bt.drivers.camera import Camera, RGBDFrame
from nava3_bt.frames import CameraIntrinsics, Pose2D

__all__ = ["Base", "BaseHealth", "Camera", "CameraIntrinsics", "Pose2D", "RGBDFrame"]
