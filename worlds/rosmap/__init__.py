"""ROS ``map_server`` maps as Worlds and back (pure numpy/cv2/scipy/yaml).

``map_file`` reads and writes the map files (the YAML beside its image) as an occupancy grid;
``cells`` holds the cell-level geometry (outlines, rectangle covers, passages); ``rooms`` splits the
free space into rooms at its narrow passages; ``world`` turns a map into a World skeleton (rooms,
walls, doors); ``furnish`` reads the user's rooms and objects files and furnishes the result
(``furnish.import_ros_map``, what ``finder world --from-ros-map`` runs).
"""
