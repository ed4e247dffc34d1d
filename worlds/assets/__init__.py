"""Asset library: Sweet Home 3D catalogue reader/converter/cache and the primitive fallback."""
