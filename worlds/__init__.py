"""Worlds as data: floor plans, furnishing rules, asset library, presets. No pybullet.

``generator.generate_world(seed, GeneratorConfig(...), catalog)`` -> ``model.World``;
``io.save_world`` / ``io.load_world`` (versioned JSON, validated); ``occupancy.ground_truth_grid``;
``presets.lab.lab_world``; ``plan.save_plan_png``; a ROS map_server map as a World with
``rosmap.furnish.import_ros_map`` (and back with ``rosmap.map_file.save_ros_map``). The furnishing tables in
``rules`` are the worlds' ground truth and are never read by the method (``finder/``).
"""
