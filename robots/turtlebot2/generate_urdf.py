"""Writes ``turtlebot2.urdf`` from the Kobuki/TurtleBot2 dimensions (run: python -m robots.turtlebot2.generate_urdf).

The URDF is committed; this script is its source of truth, so that every mass comes with the
inertia of its own primitive (solid cylinder, sphere or box) instead of hand-typed numbers.
Dimensions: kobuki_description / turtlebot_description public specifications (docs/design.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

OUT = Path(__file__).with_name("turtlebot2.urdf")

BASE_LINK_HEIGHT_M = 0.0102  # base_link above base_footprint
WHEEL_RADIUS_M = 0.035
WHEEL_WIDTH_M = 0.0206
WHEEL_Y_M = 0.115
CASTER_RADIUS_M = 0.017
# The hexagon stack of turtlebot_description's current hexagons.urdf.xacro: plates at 0.1306 / 0.1874 /
# 0.3966 m above base_link, collision discs r 0.170 m centred on base_link. (Its older revision had
# 0.1006 / 0.1574 / 0.3666 m; with the top plate that low the front edge of its mesh, 0.217 m ahead of the
# Kinect, is 19 deg above the optical axis, inside the 21.5 deg half field of view, and the top twentieth
# of every frame showed its underside. At 0.3966 m that edge is 26 deg up: out of view, as on the robot.)
# The plates' meshes span x -0.157..0.130 m (a flat front edge 0.217 m ahead of the Kinect) and y +-0.170 m:
# drawn as that box; they collide as the xacro's discs. A disc drawn instead reaches 0.170 m ahead and the
# middle plate then shows along the bottom of the frame.
PLATE_Z_M = (0.1306, 0.1874, 0.3966)  # relative to base_link
PLATE_RADIUS_M = 0.170
PLATE_BOX_M = (0.287, 0.340)
PLATE_BOX_X_M = -0.0136
PLATE_THICKNESS_M = 0.006
KINECT_RGB_XYZ_M = (-0.087, -0.0125, 0.287)  # camera_rgb_frame from base_link
KINECT_BODY_XYZ_M = (-0.031, 0.0125, -0.016)  # camera_link from camera_rgb_frame
KINECT_BODY_SIZE_M = (0.073, 0.278, 0.073)

COLOURS = {
    "kobuki_black": (0.12, 0.12, 0.13, 1.0),
    "wheel_grey": (0.2, 0.2, 0.2, 1.0),
    "plate_black": (0.08, 0.08, 0.08, 1.0),
    "standoff_silver": (0.75, 0.75, 0.78, 1.0),
    "kinect_black": (0.05, 0.05, 0.05, 1.0),
}


@dataclass(frozen=True)
class Inertia:
    ixx: float
    iyy: float
    izz: float


def cylinder_inertia(mass_kg: float, radius_m: float, length_m: float) -> Inertia:
    """Solid cylinder about its centre, axis along z."""
    side = mass_kg * (3.0 * radius_m**2 + length_m**2) / 12.0
    return Inertia(side, side, mass_kg * radius_m**2 / 2.0)


def sphere_inertia(mass_kg: float, radius_m: float) -> Inertia:
    i = 2.0 / 5.0 * mass_kg * radius_m**2
    return Inertia(i, i, i)


def box_inertia(mass_kg: float, size_m: tuple[float, float, float]) -> Inertia:
    x, y, z = size_m
    return Inertia(mass_kg * (y**2 + z**2) / 12.0, mass_kg * (x**2 + z**2) / 12.0, mass_kg * (x**2 + y**2) / 12.0)


def _f(*values: float) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def inertial(
    mass_kg: float,
    inertia: Inertia,
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> str:
    return (
        f'    <inertial>\n      <origin xyz="{_f(*xyz)}" rpy="{_f(*rpy)}"/>\n      <mass value="{mass_kg:.6g}"/>\n'
        f'      <inertia ixx="{inertia.ixx:.6g}" ixy="0" ixz="0" iyy="{inertia.iyy:.6g}" iyz="0" '
        f'izz="{inertia.izz:.6g}"/>\n    </inertial>\n'
    )


def shape(
    kind: str,
    geometry: str,
    xyz: tuple[float, float, float],
    rpy: tuple[float, float, float] = (0, 0, 0),
    material: str | None = None,
) -> str:
    mat = f'      <material name="{material}"/>\n' if material else ""
    return (
        f'    <{kind}>\n      <origin xyz="{_f(*xyz)}" rpy="{_f(*rpy)}"/>\n'
        f"      <geometry>{geometry}</geometry>\n{mat}    </{kind}>\n"
    )


def both(
    geometry: str, xyz: tuple[float, float, float], material: str, rpy: tuple[float, float, float] = (0, 0, 0)
) -> str:
    return shape("visual", geometry, xyz, rpy, material) + shape("collision", geometry, xyz, rpy)


def cyl(radius_m: float, length_m: float) -> str:
    return f'<cylinder radius="{radius_m:.6g}" length="{length_m:.6g}"/>'


def link(name: str, body: str = "") -> str:
    return f'  <link name="{name}">\n{body}  </link>\n'


def frame_link(name: str) -> str:
    """A coordinate frame. PyBullet gives links without <inertial> 1 kg and unit inertia, so
    frames carry 1 g as a 1 cm cube: negligible for the dynamics, and still self-consistent."""
    return link(name, inertial(0.001, box_inertia(0.001, (0.01, 0.01, 0.01))))


def joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
    axis: str | None = None,
) -> str:
    ax = f'    <axis xyz="{axis}"/>\n' if axis else ""
    return (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_f(*xyz)}" rpy="{_f(*rpy)}"/>\n{ax}  </joint>\n'
    )


def _standoffs(radius_m: float, length_m: float, z_m: float) -> str:
    """Four aluminium standoffs below a plate (visual and collision; their 10 g each are neglected)."""
    out = ""
    # On a 0.155 m circle at +-55 and +-100 deg: outside the Kinect's 57 deg view and clear of its body.
    for angle_deg in (55.0, -55.0, 100.0, -100.0):
        x, y = 0.155 * math.cos(math.radians(angle_deg)), 0.155 * math.sin(math.radians(angle_deg))
        out += both(cyl(radius_m, length_m), (x, y, z_m), "standoff_silver")
    return out


def build() -> str:
    parts = [
        '<?xml version="1.0"?>\n<!-- Generated by robots/turtlebot2/generate_urdf.py: edit that, not this. -->\n',
        '<robot name="turtlebot2">\n',
    ]
    for name, rgba in COLOURS.items():
        parts.append(f'  <material name="{name}"><color rgba="{_f(*rgba)}"/></material>\n')

    # Root: the footprint frame on the floor (PyBullet needs mass on the root of a moving base).
    parts.append(frame_link("base_footprint"))
    parts.append(joint("base_joint", "fixed", "base_footprint", "base_link", (0.0, 0.0, BASE_LINK_HEIGHT_M)))

    body_z = 0.05949
    body = inertial(2.4, cylinder_inertia(2.4, 0.176, 0.109), (0.0, 0.0, body_z))
    body += both(cyl(0.176, 0.109), (0.0, 0.0, body_z), "kobuki_black")
    parts.append(link("base_link", body))

    wheel_z = WHEEL_RADIUS_M - BASE_LINK_HEIGHT_M
    for side, sign in (("left", 1.0), ("right", -1.0)):
        wheel = inertial(0.1, cylinder_inertia(0.1, WHEEL_RADIUS_M, WHEEL_WIDTH_M), rpy=(-math.pi / 2, 0, 0))
        wheel += shape("visual", cyl(WHEEL_RADIUS_M, WHEEL_WIDTH_M), (0, 0, 0), (-math.pi / 2, 0, 0), "wheel_grey")
        # A sphere of the wheel's radius touches the floor at one point under the axle: a cylinder's
        # edge contacts make Bullet's wheels scrub and slip (cm of odometry error per metre).
        wheel += shape("collision", f'<sphere radius="{WHEEL_RADIUS_M}"/>', (0, 0, 0))
        parts.append(link(f"wheel_{side}_link", wheel))
        parts.append(
            joint(
                f"wheel_{side}_joint",
                "continuous",
                "base_link",
                f"wheel_{side}_link",
                (0.0, sign * WHEEL_Y_M, wheel_z),
                axis="0 1 0",
            )
        )

    caster_z = CASTER_RADIUS_M - BASE_LINK_HEIGHT_M  # flush with the wheels; the twin makes their contact compliant
    for name, x in (("caster_front", 0.115), ("caster_back", -0.135)):
        caster = inertial(0.01, sphere_inertia(0.01, CASTER_RADIUS_M))
        caster += both(f'<sphere radius="{CASTER_RADIUS_M}"/>', (0, 0, 0), "wheel_grey")
        parts.append(link(f"{name}_link", caster))
        parts.append(joint(f"{name}_joint", "fixed", "base_link", f"{name}_link", (x, 0.0, caster_z)))

    below = 0.114  # top of the Kobuki body in base_link
    for index, z in enumerate(PLATE_Z_M):
        name = ("plate_bottom", "plate_middle", "plate_top")[index]
        plate = inertial(0.25, cylinder_inertia(0.25, PLATE_RADIUS_M, PLATE_THICKNESS_M))
        box = f'<box size="{_f(*PLATE_BOX_M, PLATE_THICKNESS_M)}"/>'
        plate += shape("visual", box, (PLATE_BOX_X_M, 0.0, 0.0), material="plate_black")
        plate += shape("collision", cyl(PLATE_RADIUS_M, PLATE_THICKNESS_M), (0.0, 0.0, 0.0))
        gap = z - below - PLATE_THICKNESS_M / 2.0
        plate += _standoffs(0.006, gap, -PLATE_THICKNESS_M / 2.0 - gap / 2.0)
        parts.append(link(f"{name}_link", plate))
        parts.append(joint(f"{name}_joint", "fixed", "base_link", f"{name}_link", (0.0, 0.0, z)))
        below = z + PLATE_THICKNESS_M / 2.0

    parts.append(frame_link("camera_rgb_frame"))
    parts.append(joint("camera_rgb_joint", "fixed", "base_link", "camera_rgb_frame", KINECT_RGB_XYZ_M))
    kinect = inertial(0.564, box_inertia(0.564, KINECT_BODY_SIZE_M))
    kinect += both(f'<box size="{_f(*KINECT_BODY_SIZE_M)}"/>', (0, 0, 0), "kinect_black")
    parts.append(link("camera_link", kinect))
    parts.append(joint("camera_joint", "fixed", "camera_rgb_frame", "camera_link", KINECT_BODY_XYZ_M))
    optical_rpy = (-math.pi / 2, 0.0, -math.pi / 2)
    parts.append(frame_link("camera_rgb_optical_frame"))
    parts.append(
        joint(
            "camera_rgb_optical_joint", "fixed", "camera_rgb_frame", "camera_rgb_optical_frame", (0, 0, 0), optical_rpy
        )
    )
    parts.append(frame_link("camera_depth_frame"))
    parts.append(joint("camera_depth_joint", "fixed", "camera_rgb_frame", "camera_depth_frame", (0, 0.025, 0)))
    parts.append(frame_link("camera_depth_optical_frame"))
    parts.append(
        joint(
            "camera_depth_optical_joint",
            "fixed",
            "camera_depth_frame",
            "camera_depth_optical_frame",
            (0, 0, 0),
            optical_rpy,
        )
    )
    parts.append("</robot>\n")
    return "".join(parts)


if __name__ == "__main__":
    OUT.write_text(build())
    print(f"wrote {OUT}")
