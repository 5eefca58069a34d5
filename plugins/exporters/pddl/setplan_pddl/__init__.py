"""PDDL export of the cell's level L1 (STRIPS with typing), registered as the 'pddl' exporter."""
from .encoding import ExportError
from .export import Export, build, export_pddl
from .plans import load_names, pddl_from_steps, steps_from_pddl

__all__ = ["Export", "ExportError", "build", "export_pddl", "load_names", "pddl_from_steps",
           "steps_from_pddl"]
