"""The export's defaults, apart from export.py so that declaring the command loads no numpy
(discrete planning registers every command)."""
from __future__ import annotations

DT = 0.02          # [s] sample period of the exported points (plus every break of a profile)
SPEED = 0.5        # fraction of the velocity and acceleration limits the trajectories use
