"""Hand-made worlds (presets)."""
