"""The ros2 profile: ROS's defaults, and bad settings as one line naming file:line: key, exit
2, before any DDS entity exists."""

from __future__ import annotations

from pathlib import Path

import pytest

from nava3_bt.cli import main
from nava3_bt.drivers.robot_profile import builtin_robot_names, load_profile
from nava3_bt.ros2.settings import MAP_QOS, SENSOR_DATA, check_topic_name
from nava3_bt.yaml_document import DocumentProblem

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

PROFILE = """\
name: my-ros-robot
driver: ros2
kinematics: unicycle
footprint_radius: 0.3
limits: {max_linear: 0.5, max_angular: 1.0, max_linear_accel: 0.5, max_angular_accel: 1.0}
ros2:
  domain_id: 12
  topics:
    cmd_vel: /base/cmd_vel
    odom: {name: /base/odom, qos: {reliability: best_effort, depth: 5}}
camera:
  driver: ros2
  mount: {height: 1.0}
"""


def test_the_builtin_ros2_profile_has_ros_defaults() -> None:
    assert "ros2" in builtin_robot_names()
    settings = load_profile("ros2").ros2
    assert settings.domain_id == 0 and settings.command_rate_hz == 20.0
    assert settings.topic("cmd_vel").name == "/cmd_vel"
    assert settings.topic("cmd_vel").qos.reliability == "reliable"
    assert settings.topic("map").qos == MAP_QOS  # transient local, as map_server offers
    assert settings.topic("color").qos == SENSOR_DATA
    assert settings.frames == {"map": "map", "odom": "odom", "base": "base_link"}


def test_a_profile_sets_domain_topics_and_qos(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(PROFILE)
    settings = load_profile(str(path)).ros2
    assert settings.domain_id == 12
    assert settings.topic("cmd_vel").name == "/base/cmd_vel"
    odom = settings.topic("odom")
    assert odom.name == "/base/odom" and odom.qos.reliability == "best_effort"
    assert odom.qos.depth == 5 and odom.qos.durability == "volatile"
    assert settings.topic("tf").name == "/tf"  # untouched roles keep ROS's defaults


@pytest.mark.parametrize(
    ("change", "line", "key", "message"),
    [
        (("domain_id: 12", "domain_id: 233"), 7, "ros2.domain_id", "expected a domain id 0..232"),
        (("domain_id: 12", "domain_id: -1"), 7, "ros2.domain_id", "expected a domain id 0..232"),
        (
            ("reliability: best_effort", "reliability: sometimes"),
            10,
            "ros2.topics.odom.qos.reliability",
            "expected one of reliable, best_effort",
        ),
        (
            ("cmd_vel: /base/cmd_vel", "cmd_vel: /base/2cmd_vel"),
            9,
            "ros2.topics.cmd_vel",
            "'2cmd_vel' is not a valid name token",
        ),
        (("cmd_vel: /base/cmd_vel", "cmd_vel: /base//cmd"), 9, "ros2.topics.cmd_vel", "'//'"),
        (("cmd_vel: /base/cmd_vel", "cmd_vel: cmd vel"), 9, "ros2.topics.cmd_vel", "absolute"),
        (("depth: 5", "depth: 0"), 10, "ros2.topics.odom.qos.depth", "positive queue depth"),
        (("    cmd_vel:", "    cmd_val:"), 9, "ros2.topics.cmd_val", "did you mean 'cmd_vel'"),
    ],
)
def test_bad_ros2_settings_are_one_line_exit_2_before_anything_opens(
    tmp_path: Path, capsys, change, line, key, message
) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(PROFILE.replace(*change))
    # No peer, no DDS: had the driver opened, it would report "no subscriber", not this.
    assert main(["run", "--robot", str(path), "--instruction", "I want a cup of coffee"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert f"{path}:{line}: {key}: " in err[0] and message in err[0]
    assert "Traceback" not in err[0]


@pytest.mark.parametrize("name", ["/cmd_vel", "/camera/camera/color/image_raw", "/a_1/b"])
def test_topic_names_ros_accepts(name: str) -> None:
    assert check_topic_name(name, "t") == name


@pytest.mark.parametrize("name", ["", "/", "/cmd_vel/", "~/cmd_vel", "/cmd-vel", "/{node}/x"])
def test_topic_names_ros_rejects(name: str) -> None:
    with pytest.raises(DocumentProblem):
        check_topic_name(name, "t")
