"""setplan-pddl: a discrete level as STRIPS with typing (domain.pddl, problem.pddl, names.json),
registered as the exporter 'pddl' and the command `setplan export-pddl`.

Generic: the instances' encoding, the STRIPS text and plans both ways. What a cell's
operators are in STRIPS comes from the cell, registered as the service
`pddl-schemas/<cell>` returning a `CellSchemas` (the dual-arm cell's: its pddl_schemas.py).
"""
from .encoding import ExportError
from .export import SERVICE, CellSchemas, Export, build, export_pddl
from .plans import load_names, pddl_from_steps, steps_from_pddl

__all__ = ["SERVICE", "CellSchemas", "Export", "ExportError", "build", "export_pddl", "load_names",
           "pddl_from_steps", "steps_from_pddl"]
