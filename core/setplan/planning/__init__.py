"""Planning: per-level search, hierarchical refinement with backtracking, validation."""
from .executor import Executor
from .hierarchical import HierarchicalPlanner, plan
from .results import FailedRefinement, LevelStats, PlanNode, PlanResult, PlanStatus
from .search import Limits, SearchResult, search
from .validator import StepRef, ValidationReport, validate_plan, validate_tree

__all__ = ["Executor", "FailedRefinement", "HierarchicalPlanner", "LevelStats", "Limits",
           "PlanNode", "PlanResult", "PlanStatus", "SearchResult", "StepRef", "ValidationReport", "plan",
           "search", "validate_plan", "validate_tree"]
