"""Registers the harmonizer as a setplan optimizer, with its offline file format."""
import setplan

from .harmonize import harmonize
from .io import explain_file, save


@setplan.hookimpl
def setplan_optimizer_register(register):
    register.optimizer("harmonize", harmonize, order=0)
    # offline use: `setplan optimize --out FILE` writes, `setplan explain --domain FILE` reads
    register.exporter("optimized-domain", save)
    register.exporter("optimized-domain-explainer", explain_file)
