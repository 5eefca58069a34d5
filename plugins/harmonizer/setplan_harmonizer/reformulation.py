"""One reformulation of the harmonizer (paper, 3.4): a holder base's role re-expressed as its
elements' holder. Shared by the analysis that finds reformulations and the translator that
applies them, so that neither needs the other."""
from __future__ import annotations

from dataclasses import dataclass

HOLDER_PREFIX = "holder."


@dataclass(frozen=True)
class Reformulation:
    holder_base: str
    role: str
    element_base: str
    array: bool                 # ArrayOf role (else a direct role)
    may_be_empty: bool          # the goal base gets extended with ∅
    sources: tuple[str, ...] = ()
    inherits: tuple[str, ...] = ()      # holder roles an element takes while held
    target_base: str = ""               # the goal base the chain ends in ("": element_base)

    @property
    def target(self) -> str:
        return self.target_base or self.element_base

    def empty_id(self, holder_id: str) -> str:
        return f"∅.{holder_id}.{self.role}"

    def to_json(self) -> dict:
        return {"holder_base": self.holder_base, "role": self.role,
                "element_base": self.element_base, "array": self.array,
                "may_be_empty": self.may_be_empty, "sources": list(self.sources),
                "inherits": list(self.inherits), "target_base": self.target}

    @staticmethod
    def from_json(data: dict) -> Reformulation:
        return Reformulation(data["holder_base"], data["role"], data["element_base"], data["array"],
                             data["may_be_empty"], tuple(data.get("sources", ())),
                             tuple(data.get("inherits", ())), data.get("target_base", ""))
