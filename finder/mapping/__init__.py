"""Finder mapping: grid geometry, occupancy, semantic map, StO/OtO score maps, fusion, frontiers."""
