"""Geometric level (L2) of the dual-arm cell: collision world, motion planning, skills."""
