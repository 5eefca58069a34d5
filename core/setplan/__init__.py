"""setplan: hierarchical task-and-motion planning over set-theoretic, multi-party domains.

Plugins write `@setplan.hookimpl` functions; users call `Kernel.discover().compose(...)`
and plan with `plan(domain)`.
"""
from .concepts import (
                       ArrayOf,
                       Ball,
                       Box,
                       Composite,
                       Concept,
                       ConceptBase,
                       EmptyElement,
                       Everything,
                       FiniteSet,
                       Instance,
                       Interval,
                       Pose,
                       PoseRegion,
                       UndecidableInclusion,
                       Union,
                       more_detailed,
                       same_set,
)
from .domain import CellModel, Domain, DomainError, DomainProblem, ProductModel, Translation
from .hookspecs import hookimpl, hookspec
from .kernel import Kernel
from .operators import BLACK_BOX, FORMULA, ApplyContext, InputRole, Operator, OperatorFailure, Outcome, OutputRole, Step
from .planning.executor import Executor
from .planning.results import PlanStatus
from .refinement import RefinementVerdict, Signature, check_refinement
from .registry import PluginError
from .state import State, match_goal

__version__ = "0.1.0"

__all__ = [
                       "BLACK_BOX",
                       "FORMULA",
                       "ApplyContext",
                       "ArrayOf",
                       "Ball",
                       "Box",
                       "CellModel",
                       "Composite",
                       "Concept",
                       "ConceptBase",
                       "Domain",
                       "DomainError",
                       "DomainProblem",
                       "EmptyElement",
                       "Everything",
                       "Executor",
                       "FiniteSet",
                       "InputRole",
                       "Instance",
                       "Interval",
                       "Kernel",
                       "Operator",
                       "OperatorFailure",
                       "Outcome",
                       "OutputRole",
                       "PlanStatus",
                       "PluginError",
                       "Pose",
                       "PoseRegion",
                       "ProductModel",
                       "RefinementVerdict",
                       "Signature",
                       "State",
                       "Step",
                       "Translation",
                       "UndecidableInclusion",
                       "Union",
                       "__version__",
                       "check_refinement",
                       "hookimpl",
                       "hookspec",
                       "match_goal",
                       "more_detailed",
                       "same_set",
]
