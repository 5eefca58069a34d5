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
    def of(operator) -> Signature:
        return Signature(tuple((r.name, r.concept) for r in operator.inputs),
                         tuple((r.name, r.concept) for r in operator.outputs), operator.name)


@dataclass
class RefinementVerdict:
    """`holds` is True only when every condition was decided and holds. Where a concept kind
    cannot decide an inclusion, the verdict lists it under `undecided` instead of calling a
    condition violated: "undecidable" is an honest third answer, not a failure of the plan."""

    holds: bool
    reasons: list[str] = field(default_factory=list)
    undecided: list[str] = field(default_factory=list)

    def __bool__(self) -> bool:
        return self.holds

    @property
    def status(self) -> str:
        return "holds" if self.holds else ("fails" if self.reasons else "undecidable")

    def explain(self) -> str:
        if self.holds:
            return "refinement holds"
        if self.reasons:
            text = "refinement fails: " + "; ".join(self.reasons)
            return text + ("; undecidable: " + "; ".join(self.undecided) if self.undecided else "")
        return "refinement undecidable: " + "; ".join(self.undecided)


class _Inclusions:
    """more_detailed, with the undecidable pairs remembered rather than read as False."""

    def __init__(self) -> None:
        self.undecided: list[str] = []

    def __call__(self, a: Concept, b: Concept) -> bool | None:
        try:
            return more_detailed(a, b)
        except UndecidableInclusion as exc:
            self.undecided.append(str(exc))
            return None


def _any(verdicts) -> bool | None:
    """True if one is True, else None if one is undecided, else False."""
    seen_none = False
    for v in verdicts:
        if v is True:
            return True
        seen_none |= v is None
    return None if seen_none else False


def check_refinement(abstract: Signature, network: Signature) -> RefinementVerdict:
    """Decide whether `network` refines `abstract`, with every violated condition explained
    and every inclusion no kind could decide reported as undecidable."""
    md = _Inclusions()
    reasons: list[str] = []
    undecided: list[str] = []
    abstract_bases = {c.base for _, c in abstract.inputs}
    for name, concept in network.inputs:
        if concept.base not in abstract_bases:
            continue                                  # orthogonal: a base the abstract never reads
        verdict = _any(md(concept, c) for _, c in abstract.inputs)
        if verdict is False:
            reasons.append(f"condition 1 (inputs): network input {name!r} ({concept.describe()}) "
                           f"is neither more detailed than an abstract input nor orthogonal")
        elif verdict is None:
            undecided.append(f"condition 1 (inputs): network input {name!r}: {md.undecided[-1]}")
    for name, concept in abstract.outputs:
        verdict = _any(md(c, concept) for _, c in network.outputs)
        if verdict is False:
            reasons.append(f"condition 2 (outputs): no network output is more detailed than "
                           f"abstract output {name!r} ({concept.describe()})")
        elif verdict is None:
            undecided.append(f"condition 2 (outputs): abstract output {name!r}: {md.undecided[-1]}")
    for name, concept in abstract.inputs:
        n_abstract = sum(1 for _, c in abstract.inputs if c.base == concept.base)
        n_network = sum(1 for _, c in network.inputs if c.base == concept.base)
        if n_abstract != n_network:
            reasons.append(f"condition 3 (cardinality): class {concept.base!r} of abstract input "
                           f"{name!r} has {n_abstract} abstract inputs but {n_network} network inputs")
    return RefinementVerdict(not reasons and not undecided, reasons, undecided)
