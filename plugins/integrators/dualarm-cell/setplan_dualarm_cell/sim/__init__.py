"""L3 execution level: the SAPIEN 3 simulation of the dual-arm screw-assembly cell."""
from .assembly import ScrewOutcome
from .camera import StaticCloud, WristImage
from .execution import ExecOutcome
from .scene import SimCell

__all__ = ["SimCell", "ExecOutcome", "ScrewOutcome", "StaticCloud", "WristImage"]
