"""The method's door to a ROS robot over rosbridge (the ``ros`` extra: roslibpy).

:mod:`finder.ros.messages` converts rosbridge's JSON messages to and from :mod:`finder.types`
(pure, no network); :mod:`finder.ros.topics` names the TurtleBot2's topics and frames;
:mod:`finder.ros.robot` implements :class:`finder.robot.Robot` over a rosbridge connection.
"""
