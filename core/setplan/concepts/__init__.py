"""Declarative knowledge: concept bases, concepts of several kinds, instances.

numpy is imported inside the kinds that compute with it (boxes, balls, pose regions,
sampling), not here: a discrete model's start-up does not load it."""
from .array import ArrayOf, array_base
from .base import Concept, ConceptBase, UndecidableInclusion, more_detailed, same_set
from .composite import Composite, EmptyElement
from .finite import Everything, FiniteSet
from .instances import Instance, Pose
from .numeric import Ball, Box, Interval
from .pose import PoseRegion, matrix_to_quat, quat_to_matrix
from .union import Union

__all__ = ["ArrayOf", "Ball", "Box", "Composite", "Concept", "ConceptBase", "EmptyElement",
           "Everything", "FiniteSet", "Instance", "Interval", "Pose", "PoseRegion",
           "UndecidableInclusion", "Union", "array_base", "matrix_to_quat", "more_detailed",
           "quat_to_matrix", "same_set"]
