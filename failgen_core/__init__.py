"""failgen_core package."""
