"""Integrator plugin: the dual-arm screw-assembly cell."""
