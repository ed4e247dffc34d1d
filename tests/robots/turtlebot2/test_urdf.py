"""The TurtleBot2 description: valid URDF, the expected tree, primitive-consistent inertias."""

from __future__ import annotations

import math
import shutil
import subprocess
import xml.etree.ElementTree as ET

import pybullet as pb
import pytest

from robots import turtlebot2_urdf
from robots.turtlebot2.generate_urdf import build
from twin.sim.simulation import Simulation

pytestmark = pytest.mark.sim

EXPECTED_LINKS = {
    "base_footprint",
    "base_link",
    "wheel_left_link",
    "wheel_right_link",
    "caster_front_link",
    "caster_back_link",
    "plate_bottom_link",
    "plate_middle_link",
    "plate_top_link",
    "camera_link",
    "camera_rgb_frame",
    "camera_rgb_optical_frame",
    "camera_depth_frame",
    "camera_depth_optical_frame",
}


def attr(element: ET.Element | None, child: str, key: str) -> float:
    assert element is not None
    node = element.find(child)
    assert node is not None and node.get(key) is not None, f"missing {child}@{key}"
    return float(node.get(key, "nan"))


def test_committed_urdf_matches_its_generator() -> None:
    assert turtlebot2_urdf().read_text() == build()


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="liburdfdom-tools not installed")
def test_check_urdf_accepts_it() -> None:
    result = subprocess.run(["check_urdf", str(turtlebot2_urdf())], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Successfully Parsed XML" in result.stdout


def test_links_and_inertias_are_physical() -> None:
    root = ET.parse(turtlebot2_urdf()).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    assert set(links) == EXPECTED_LINKS
    base = links["base_link"].find("inertial")
    assert base is not None
    # Solid cylinder r 0.176 m, length 0.109 m, 2.4 kg.
    assert attr(base, "mass", "value") == pytest.approx(2.4)
    assert attr(base, "inertia", "izz") == pytest.approx(2.4 * 0.176**2 / 2, rel=1e-4)
    assert attr(base, "inertia", "ixx") == pytest.approx(2.4 * (3 * 0.176**2 + 0.109**2) / 12, rel=1e-4)
    for name, link in links.items():
        inertial = link.find("inertial")
        assert inertial is not None, f"{name} has no inertial (PyBullet would give it 1 kg)"
        values = [attr(inertial, "inertia", k) for k in ("ixx", "iyy", "izz")]
        assert all(v > 0 for v in values)
        a, b, c = sorted(values)
        assert c <= a + b + 1e-12, f"{name}: principal moments violate the triangle inequality"


def test_loads_in_pybullet_with_expected_joints() -> None:
    with Simulation() as sim:
        body = pb.loadURDF(str(turtlebot2_urdf()), physicsClientId=sim.client_id)
        joints = {}
        for j in range(pb.getNumJoints(body, physicsClientId=sim.client_id)):
            info = pb.getJointInfo(body, j, physicsClientId=sim.client_id)
            joints[info[1].decode()] = (info[2], info[12].decode(), tuple(info[13]))
        assert {child for _, child, _ in joints.values()} | {"base_footprint"} == EXPECTED_LINKS
        for side in ("left", "right"):
            kind, child, _ = joints[f"wheel_{side}_joint"]
            assert kind == pb.JOINT_REVOLUTE and child == f"wheel_{side}_link"  # continuous loads as revolute
            xml_joint = ET.parse(turtlebot2_urdf()).getroot().find(f"joint[@name='wheel_{side}_joint']")
            assert xml_joint is not None and xml_joint.get("type") == "continuous"
            assert xml_joint.find("axis").get("xyz") == "0 1 0"  # type: ignore[union-attr]
        fixed = [name for name, (kind, _, _) in joints.items() if kind == pb.JOINT_FIXED]
        assert len(fixed) == len(joints) - 2
        total = sum(pb.getDynamicsInfo(body, j, physicsClientId=sim.client_id)[0] for j in range(-1, len(joints)))
        assert 3.5 < total < 4.5  # Kobuki 2.4 kg + wheels, plates and Kinect


def test_camera_sits_where_the_turtlebot_has_it() -> None:
    with Simulation() as sim:
        body = pb.loadURDF(str(turtlebot2_urdf()), physicsClientId=sim.client_id)
        names = {
            pb.getJointInfo(body, j, physicsClientId=sim.client_id)[12].decode(): j
            for j in range(pb.getNumJoints(body, physicsClientId=sim.client_id))
        }
        rgb = pb.getLinkState(
            body, names["camera_rgb_frame"], computeForwardKinematics=True, physicsClientId=sim.client_id
        )
        assert rgb[4] == pytest.approx((-0.087, -0.0125, 0.287 + 0.0102), abs=1e-6)
        depth = pb.getLinkState(
            body, names["camera_depth_frame"], computeForwardKinematics=True, physicsClientId=sim.client_id
        )
        assert depth[4][1] - rgb[4][1] == pytest.approx(0.025, abs=1e-6)
        optical = pb.getLinkState(
            body, names["camera_rgb_optical_frame"], computeForwardKinematics=True, physicsClientId=sim.client_id
        )
        R = pb.getMatrixFromQuaternion(optical[5])
        # Optical z (third column) points along the robot's +x, optical x along -y, optical y along -z.
        assert (R[2], R[5], R[8]) == pytest.approx((1.0, 0.0, 0.0), abs=1e-7)
        assert (R[0], R[3], R[6]) == pytest.approx((0.0, -1.0, 0.0), abs=1e-7)
        assert math.isclose(R[7], -1.0, abs_tol=1e-7)


def test_the_kinect_sees_none_of_the_robot() -> None:
    """The real TurtleBot2's Kinect does not see its own plates: the top plate's front edge (0.217 m ahead of
    the camera, underside at 0.3936 m) lies 26 deg above the optical axis, outside the 21.5 deg half field of
    view, and the middle plate's 24 deg below it."""
    from tests.twin.sim.helpers import make_robot
    from twin.sim.kinect_config import KinectConfig
    from twin.sim.robot_config import TurtleBot2Config

    with Simulation() as sim:
        robot = make_robot(sim, config=TurtleBot2Config(kinect=KinectConfig(width_px=640, height_px=480)))
        capture = robot.capture_with_truth()
        assert not (capture.body_ids == robot.body_id).any()
