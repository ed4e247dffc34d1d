"""Worlds as data: floor plans, furnishing rules, asset library, presets. No pybullet."""
