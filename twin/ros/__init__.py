"""The twin behind the robot's door: a rosbridge v2 server and one twin episode served through it."""
