"""Registers the harmonizer as a setplan optimizer."""
import setplan

from .harmonize import harmonize


@setplan.hookimpl
def setplan_optimizer_register(register):
    register.optimizer("harmonize", harmonize, order=0)
