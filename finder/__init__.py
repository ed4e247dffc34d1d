"""Finder: VLM-based multi-object search (the method). Never imports the simulator."""
