"""Driver seams (Base, Camera) and their value types; real drivers live beside them."""

from nava3_bt.drivers.base import Base, BaseHealth, Pose2D
from nava3_bt.drivers.camera import Camera, CameraIntrinsics, RGBDFrame

__all__ = ["Base", "BaseHealth", "Camera", "CameraIntrinsics", "Pose2D", "RGBDFrame"]
