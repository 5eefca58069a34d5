"""Registers the harmonizer as a setplan optimizer, with its offline file format."""
import setplan

from .explain import explain_file
from .harmonize import harmonize
from .io import save


@setplan.hookimpl
def setplan_optimizer_register(register):
    register.optimizer("harmonize", harmonize, order=0)
    # offline use: `setplan optimize --out FILE` writes, `setplan explain --domain FILE` reads
    register.exporter("optimized-domain", save)
    register.exporter("optimized-domain-explainer", explain_file)
