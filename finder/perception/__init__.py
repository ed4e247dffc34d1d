"""Finder perception: detectors, masks, target waypoints, text embeddings, scene scorers."""
