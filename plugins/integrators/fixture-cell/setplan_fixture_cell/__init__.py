"""Integrator plugin: a one-arm cell whose fixture holds the box from below while the arm drives
the screws. Built from the geometry and simulation engines; see docs/roles/integrator.md."""
