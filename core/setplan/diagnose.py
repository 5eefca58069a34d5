"""Why a run ended without a plan, in the model's words: which parts of the overall goal the
planner's last state does not meet, and for each, what keeps the operators that produce its
concept base from applying there - an input role no instance fills, or a precondition (with
the rules folded into it) that refuses every binding. A bare `no-plan` says neither."""
from __future__ import annotations

import itertools
from collections.abc import Sequence

from .domain import Domain
from .state import State, match_goal

MAX_BINDINGS = 2000         # bindings tried per operator (the diagnosis must stay cheap)


def unmet_goal(domain: Domain, state: State) -> list:
    """The overall goal's concepts `state` does not meet, one by one."""
    return [c for c in domain.goal if match_goal(state, [c]) is None]


def blocked(op, state: State) -> str:
    """Why `op` cannot apply in `state` ('' where it can)."""
    pools = []
    for role in op.inputs:
        pool = [i for i in state.of_base(role.concept.base) if role.concept.contains(i)]
        if not pool:
            return f"no instance in the state fills input role {role.name!r} ({role.concept.describe()})"
        pools.append(pool)
    tried = refused = 0
    for combo in itertools.islice(itertools.product(*pools), MAX_BINDINGS):
        if len({i.id for i in combo}) != len(combo):
            continue
        tried += 1
        binding = {r.name: inst for r, inst in zip(op.inputs, combo)}
        if op.precondition is not None and not op.precondition(binding, state):
            refused += 1
            continue
        return ""
    if not tried:
        return "its input roles cannot be filled by distinct instances"
    rules = list(getattr(op, "rules", None) or [])
    return (f"its precondition refuses all {refused} bindings"
            + (f" (rules folded into it: {'; '.join(rules)})" if rules else ""))


def why_no_plan(domain: Domain, state: State, levels: Sequence[str] | None = None) -> list[str]:
    """Lines for a user: each unmet goal part, and per operator (of `levels`, default the
    domain's) that produces its base, why it does not apply in the planner's last state."""
    lines = []
    levels = list(levels or domain.levels)
    for concept in unmet_goal(domain, state):
        lines.append(f"unreached goal part: {concept.describe()}")
        producers = [op for op in domain.operators if op.level in levels
                     and any(r.concept.base == concept.base for r in op.outputs)]
        if not producers:
            lines.append(f"  no operator of {', '.join(levels)} produces instances of {concept.base!r}")
        for op in producers:
            why = blocked(op, state)
            where = f" from {op.origin}" if op.origin else ""
            lines.append(f"  {op.name} ({op.level}{where}): " + (why or "applies here; the search ran out "
                                                                   "on what follows it"))
    return lines
