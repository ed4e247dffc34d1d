"""Finder navigation: global planners, local velocity controller, recoveries."""
