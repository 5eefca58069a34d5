"""The refinement relation between an abstract operator and a network of detailed operators
(paper, section 3.2), as a predicate that explains itself.

A network π̂ refines π̃ when
  1. every network input is more detailed than some abstract input, or orthogonal to all
     of them (a concept base that no abstract input has);
  2. every abstract output is matched by a more detailed network output;
  3. for every abstract input, the number of abstract inputs of its concept class equals
     the number of network inputs of that class (cardinality).
Concept classes are concept bases.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .concepts import Concept, UndecidableInclusion, more_detailed


@dataclass(frozen=True)
class Signature:
    """Named input and output concepts: of an operator, or of a network of operators."""

    inputs: tuple[tuple[str, Concept], ...]
    outputs: tuple[tuple[str, Concept], ...]
    name: str = ""

    @staticmethod
    def of(operator) -> "Signature":
        return Signature(tuple((r.name, r.concept) for r in operator.inputs),
                         tuple((r.name, r.concept) for r in operator.outputs), operator.name)


@dataclass
class RefinementVerdict:
    holds: bool
    reasons: list[str] = field(default_factory=list)

    def __bool__(self) -> bool:
        return self.holds

    def explain(self) -> str:
        return "refinement holds" if self.holds else "refinement fails: " + "; ".join(self.reasons)


def _md(a: Concept, b: Concept) -> bool:
    try:
        return more_detailed(a, b)
    except UndecidableInclusion:
        return False


def check_refinement(abstract: Signature, network: Signature) -> RefinementVerdict:
    """Decide whether `network` refines `abstract`, with every violated condition explained."""
    reasons: list[str] = []
    abstract_bases = {c.base for _, c in abstract.inputs}
    for name, concept in network.inputs:
        if concept.base not in abstract_bases:
            continue                                  # orthogonal: a base the abstract never reads
        if not any(_md(concept, c) for _, c in abstract.inputs):
            reasons.append(f"condition 1 (inputs): network input {name!r} ({concept.describe()}) "
                           f"is neither more detailed than an abstract input nor orthogonal")
    for name, concept in abstract.outputs:
        if not any(_md(c, concept) for _, c in network.outputs):
            reasons.append(f"condition 2 (outputs): no network output is more detailed than "
                           f"abstract output {name!r} ({concept.describe()})")
    for name, concept in abstract.inputs:
        n_abstract = sum(1 for _, c in abstract.inputs if c.base == concept.base)
        n_network = sum(1 for _, c in network.inputs if c.base == concept.base)
        if n_abstract != n_network:
            reasons.append(f"condition 3 (cardinality): class {concept.base!r} of abstract input "
                           f"{name!r} has {n_abstract} abstract inputs but {n_network} network inputs")
    return RefinementVerdict(not reasons, reasons)
