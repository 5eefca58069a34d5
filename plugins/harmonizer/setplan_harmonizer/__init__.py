"""setplan harmonizer: re-express holder concepts in the goal's concept base (paper, 3.4).

An abstract, product-centric level hands down goals over the goal base; a tool-centric level
nests those instances inside holders, where no goal can see them. Harmonizing makes held
elements top-level instances of the goal base, so intermediate goals are met while held.
"""
from .analysis import Analysis, analyze
from .concepts import translate_concept
from .harmonize import harmonize
from .plan_translation import StepRef, translate_plan
from .reformulation import Reformulation
from .translation import HOLDER, Translator

__all__ = [
           "HOLDER",
           "Analysis",
           "Reformulation",
           "StepRef",
           "Translator",
           "analyze",
           "harmonize",
           "translate_concept",
           "translate_plan",
]
