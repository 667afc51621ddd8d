"""The expected effects of every keyframe of a task, derived from the task file alone."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from failgen_core.sim import shapes
from failgen_core.tasks.predicates import bodies_in
from failgen_core.tasks.schema import TaskSpec

REACH_TOLERANCE_M = 0.02  # default position tolerance of the reach rule
REACH_TOLERANCE_RAD = 0.35  # orientation tolerance of the reach rule (20 degrees)
GRASP_OFFSET_M = 0.02  # a close within this distance of an object's centre takes hold of it
GRASPABLE_FIXTURE_POINTS = ("handle", "knob", "door_handle", "grip")


@dataclass(frozen=True)
class Rule:
    """One expected effect of a keyframe, derived from the task file."""

    kind: str  # reach, holds, closed, released, term, keeps, invariant, undisturbed
    body: str | None = None  # the body the rule is about
    expr: dict[str, Any] | None = None  # success leaf (term / keeps / invariant)
    tolerance_m: float = REACH_TOLERANCE_M



def leaf_name(expr: dict[str, Any]) -> str:
    (name, args), = expr.items()
    if name in ("all", "any", "not"):
        return json.dumps(expr, sort_keys=True, separators=(",", ":"))
    inner = ",".join(str(v) if not isinstance(v, list) else "+".join(v) for v in args.values())
    return f"{name}({inner})"


def _leaves(expr: dict[str, Any], negated: bool = False) -> list[tuple[dict[str, Any], bool]]:
    """Conjunctive leaves of a success expression: (leaf, negated). ``any`` and ``not(all)`` stay whole."""
    (name, args), = expr.items()
    if name == "all" and not negated:
        return [leaf for sub in args for leaf in _leaves(sub, negated)]
    if name == "not":
        (inner, _), = args.items()
        if inner in ("all", "any"):
            return [(expr, False)]
        return _leaves(args, not negated)
    if name == "pressed_in_order" and not negated:
        return [*[({"pressed": {"button": b}}, False) for b in args["buttons"]], (expr, False)]
    return [(expr, negated)]


def graspable(task: TaskSpec, k: int) -> str | None:
    """The body keyframe k grasps when it closes (an object's centre, a fixture handle), else None."""
    kf = task.keyframes[k]
    if kf.gripper != "close" or kf.anchor in ("world", "gripper"):
        return None
    objects = {o.name: o for o in task.objects}
    if kf.anchor in objects:
        rim = shapes.grasp_radius(objects[kf.anchor].shape, objects[kf.anchor].size)  # a ring: its rim
        off = kf.offset
        near = kf.point == "center" and math.hypot(math.hypot(off[0], off[1]) - rim, off[2]) <= GRASP_OFFSET_M
        return kf.anchor if near else None
    near = kf.point in GRASPABLE_FIXTURE_POINTS and math.hypot(*kf.offset) <= GRASP_OFFSET_M
    return kf.anchor if near else None


def holding(task: TaskSpec) -> list[str | None]:
    """The body the hand is expected to hold at the end of each keyframe."""
    out: list[str | None] = []
    held: str | None = None
    for k, kf in enumerate(task.keyframes):
        if kf.gripper == "close":
            held = graspable(task, k)
        elif kf.gripper == "open":
            held = None
        out.append(held)
    return out


def _term_keyframe(task: TaskSpec, leaf: dict[str, Any], held: list[str | None]) -> int:
    """The keyframe by whose end a positive success leaf is expected to be true."""
    (name, args), = leaf.items()
    last = len(task.keyframes) - 1
    obj = args.get("object") or args.get("fixture")  # a held fixture (drawer, lid) counts from its release too
    if obj is not None and obj in held:
        ranges = [k for k, h in enumerate(held) if h == obj]
        end = max(ranges)
        if name == "lifted":
            return end
        return min(end + 1, last)  # the open that releases it
    names = set(bodies_in(leaf))
    anchored = [k for k, kf in enumerate(task.keyframes) if kf.anchor in names]
    return max(anchored) if anchored else last


def expected_effects(task: TaskSpec) -> list[list[Rule]]:
    """The rules of every keyframe of a task, derived from the task file alone."""
    held = holding(task)
    n = len(task.keyframes)
    terms: list[list[Rule]] = [[] for _ in range(n)]
    invariants: list[Rule] = []
    positive_bodies: set[str] = set()
    for leaf, negated in _leaves(task.success):
        if negated:
            invariants.append(Rule("invariant", expr={"not": leaf}))
            continue
        positive_bodies.update(bodies_in(leaf))
        k_term = _term_keyframe(task, leaf, held)
        terms[k_term].append(Rule("term", expr=leaf))
        for later in range(k_term + 1, n):
            terms[later].append(Rule("keeps", expr=leaf))
    anchors = {kf.anchor for kf in task.keyframes}
    untouched = [o.name for o in task.objects if o.name not in anchors and o.name not in positive_bodies]
    rules: list[list[Rule]] = []
    for k, kf in enumerate(task.keyframes):
        own: list[Rule] = []
        closes_on = graspable(task, k)
        has_term = any(r.kind == "term" for r in terms[k])
        if closes_on is not None:
            own.append(Rule("holds", body=closes_on))
        elif kf.gripper == "close":
            own.append(Rule("closed"))
        elif held[k] is not None:
            own.append(Rule("holds", body=held[k]))
        if kf.gripper == "open" and k > 0 and held[k - 1] is not None:
            own.append(Rule("released", body=held[k - 1]))
        if closes_on is None and not has_term:
            tol = kf.reach_tolerance_m if kf.reach_tolerance_m is not None else REACH_TOLERANCE_M
            own.append(Rule("reach", tolerance_m=tol))
        own.extend(terms[k])
        own.extend(invariants)
        own.extend(Rule("undisturbed", body=b) for b in untouched)
        rules.append(own)
    return rules
