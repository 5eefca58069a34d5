"""The geometric level's names: the level, its concept base and the world concept.

Both the twins (twin.py) and their networks (network.py) are written against these; they
stand in a module of their own, which imports only the kernel, so that twin.py can build on
network.py without network.py reaching back into twin.py (no import cycle).
"""
from __future__ import annotations

from setplan import Composite

GEOMETRY = "Geometry"
WORLD = Composite(GEOMETRY, {}, ids=["world"], name="GeometricWorld")
LEVEL = "L2"
