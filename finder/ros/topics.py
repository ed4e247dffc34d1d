"""The topics, message types and frames of a TurtleBot2 (Kobuki + Kinect), all configurable.

Defaults are ROS 1 ``turtlebot_bringup`` (``minimal.launch`` + ``3dsensor.launch``): the Kobuki
driver's odometry (remapped to ``/odom``), velocity input and bumper events, the Kinect's RGB,
registered depth and RGB camera info, tf, the sim clock, the building's map, and the twin's
evaluation topics on which the method reports what it declared found and when it finished (a real
robot ignores them). :meth:`RosTopics.ros2_defaults` is a ROS 2 TurtleBot2: ``kobuki_ros``'s node
(relative names, launched without a namespace: ``/commands/velocity``, ``/events/bumper``) and the
same camera names.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from types import MappingProxyType

from finder.errors import ConfigError

# topic field -> ROS 1 message type ("package/Name"); ROS 2 inserts "/msg/" (see RosTopics.message_type)
MESSAGE_TYPES = MappingProxyType({
    "odometry": "nav_msgs/Odometry",
    "velocity": "geometry_msgs/Twist",
    "bumper": "kobuki_msgs/BumperEvent",
    "rgb": "sensor_msgs/Image",
    "depth": "sensor_msgs/Image",
    "camera_info": "sensor_msgs/CameraInfo",
    "tf": "tf2_msgs/TFMessage",
    "tf_static": "tf2_msgs/TFMessage",
    "clock": "rosgraph_msgs/Clock",
    "map": "nav_msgs/OccupancyGrid",
    "found": "std_msgs/String",
    "status": "std_msgs/String",
})
ROS2_PACKAGES = MappingProxyType({"kobuki_msgs": "kobuki_ros_interfaces"})  # renamed in ROS 2


@dataclass(frozen=True)
class RosTopics:
    """Topic and frame names of the robot.

    ``velocity``: the Kobuki's own input (geometry_msgs/Twist). A full stack normally runs a
    ``cmd_vel_mux`` in front of it and a navigation client publishes to one of its inputs, such as
    ``/cmd_vel_mux/input/navi``, so that teleoperation and the safety controller take priority: set
    it there on such a robot. ``depth``: registered depth, 16UC1 (mm) or 32FC1 (m). ``found`` and
    ``status``: std_msgs/String carrying JSON (see :mod:`finder.ros.messages`). ``ros2``: ROS 2 type
    names (``nav_msgs/msg/Odometry``) and stamps.
    """

    odometry: str = "/odom"
    velocity: str = "/mobile_base/commands/velocity"
    bumper: str = "/mobile_base/events/bumper"
    rgb: str = "/camera/rgb/image_raw"
    depth: str = "/camera/depth_registered/image_raw"
    camera_info: str = "/camera/rgb/camera_info"
    tf: str = "/tf"
    tf_static: str = "/tf_static"
    clock: str = "/clock"
    map: str = "/map"
    found: str = "/finder/found"
    status: str = "/finder/status"
    ros2: bool = False
    map_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_footprint"
    camera_frame: str = "camera_rgb_optical_frame"  # the images' frame when their header leaves it empty

    def __post_init__(self) -> None:
        names = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "ros2"}
        for name, value in names.items():
            if not isinstance(value, str) or not value.strip() or any(c.isspace() for c in value):
                raise ConfigError(f"RosTopics.{name} must be a name without spaces, got {value!r}")
        topics = [names[name] for name in MESSAGE_TYPES]
        if len(set(topics)) != len(topics):
            raise ConfigError(f"RosTopics: two kinds of message share a topic ({', '.join(topics)})")

    @classmethod
    def ros2_defaults(cls) -> RosTopics:
        """A TurtleBot2 on ROS 2: kobuki_ros's velocity and bumper topics, ROS 2 message types."""
        return cls(velocity="/commands/velocity", bumper="/events/bumper", ros2=True)

    def message_type(self, topic_field: str) -> str:
        """The message type of a topic field (``"odometry"`` -> ``nav_msgs/Odometry``, or ROS 2's name)."""
        if topic_field not in MESSAGE_TYPES:
            raise ConfigError(f"RosTopics has no topic {topic_field!r}; topics: {', '.join(MESSAGE_TYPES)}")
        package, name = MESSAGE_TYPES[topic_field].split("/")
        if not self.ros2:
            return f"{package}/{name}"
        return f"{ROS2_PACKAGES.get(package, package)}/msg/{name}"

    def topic(self, topic_field: str) -> str:
        """The topic name of a topic field (``"rgb"`` -> ``/camera/rgb/image_raw``)."""
        self.message_type(topic_field)  # an unknown field fails here
        return str(getattr(self, topic_field))
