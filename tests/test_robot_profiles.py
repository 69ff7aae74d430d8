"""Robot profiles: the built-ins load, mistakes are one line naming file, line and key."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from nava3_bt.cli import main
from nava3_bt.drivers.realman_can import RealManCanBase
from nava3_bt.drivers.registry import open_base
from nava3_bt.drivers.robot_profile import ProfileError, builtin_robot_names, load_profile
from nava3_bt.errors import UserError

GOOD = """\
name: my-base
driver: realman-can
kinematics: unicycle
footprint_radius: 0.3
track_width: 0.5
limits: {max_linear: 0.5, max_angular: 1.0, max_linear_accel: 0.5, max_angular_accel: 1.0}
can: {interface: virtual, channel: profile-test}
camera: {driver: realsense, mount: {height: 1.0}}
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "robot.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_builtin_profiles_load() -> None:
    assert builtin_robot_names() == ["go2", "realman-can", "realman-tcp", "ros2", "sim"]
    for name in builtin_robot_names():
        assert load_profile(name).name == name
    go2 = load_profile("go2")
    assert go2.kinematics == "holonomic" and go2.limits.max_lateral > 0
    assert RealManCanBase.profile_keywords(load_profile("realman-can"))["track_width"] == 0.55


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("driver: realman-can", "driver: roomba"), ":2: driver: expected one of sim, realman-can"),
        (("track_width: 0.5\n", ""), "the realman-can driver needs track_width"),
        (("footprint_radius: 0.3", "footprint_radius: -1"), ":4: footprint_radius: must be > 0"),
        (
            ("max_linear: 0.5", "max_linaer: 0.5"),
            "unknown key 'max_linaer' (did you mean 'max_linear'?)",
        ),
        (
            ("kinematics: unicycle", "kinematics: holonomic"),
            "the realman-can driver drives a unicycle",
        ),
        (("{height: 1.0}", "{height: 1.0, roll: 3}"), "camera.mount.roll: unknown key 'roll'"),
        (("name: my-base", "name: [my-base"), "malformed YAML"),
    ],
)
def test_bad_profiles_name_the_problem(tmp_path: Path, change, message) -> None:
    path = _write(tmp_path, GOOD.replace(*change))
    with pytest.raises(ProfileError) as error:
        load_profile(str(path))
    assert message in str(error.value) and str(path) in str(error.value)


def test_cli_reports_a_bad_profile_in_one_line_and_moves_nothing(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, GOOD.replace("track_width: 0.5\n", ""))
    assert main(["robots", str(path)]) == 2
    assert main(["run", "--robot", str(path), "--instruction", "I want a cup of coffee"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("needs track_width" in line for line in err)
    assert main(["run", "--robot", "roomba", "--instruction", "coffee"]) == 2
    assert "unknown robot 'roomba'" in capsys.readouterr().err


def test_robots_lists_every_profile(capsys) -> None:
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name in builtin_robot_names():
        assert f"{name}: " in out


@pytest.mark.realtime
def test_open_base_uses_the_profile_and_rejects_sim(tmp_path: Path) -> None:
    import can

    profile = load_profile(str(_write(tmp_path, GOOD)))
    listener = can.Bus(interface="virtual", channel="profile-test")
    base = open_base(profile)  # the profile's python-can keywords open the bus
    try:
        message = listener.recv(timeout=1.0)
        assert message is not None and message.arbitration_id == 0x421  # into CAN mode
        assert base.limits.max_linear == 0.5 and base.track_width == 0.5
    finally:
        base.close()
        listener.shutdown()
    with pytest.raises(UserError, match="built by the simulator"):
        open_base(load_profile("sim"))
