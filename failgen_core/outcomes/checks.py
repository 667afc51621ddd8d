"""Evaluating a task's rules on a recording: the measured outcome of every sub-task."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from failgen_core.outcomes.explain import describe, direction_words, fmt_m, quat_angle, term_message
from failgen_core.outcomes.recording import RecordedScene, Recording, body_geometry
from failgen_core.outcomes.rules import REACH_TOLERANCE_RAD, Rule, expected_effects, leaf_name
from failgen_core.tasks.predicates import PredicateContext, bodies_in, evaluate

CLOSED_FINGER_M = 0.006  # each finger nearer than this to the centre line: the gripper is closed
DISTURBED_M = 0.02  # an untouched body that moved further than this was disturbed
TERM_SETTLE_STEPS = 120  # a success term may come true this long after its keyframe ends (a pushed lid falls shut)


@dataclass(frozen=True)
class CheckResult:
    """A rule evaluated on a recording."""

    rule: str  # e.g. "reach", "holds:red_block", "term:on_top(red_block,blue_block)"
    ok: bool | None  # None: not computable from this recording
    message: str  # what the frames show, with measured quantities (for a failure)
    measured: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class SubtaskOutcome:
    """The measured outcome of one sub-task."""

    k: int
    ok: bool  # every computable rule passed
    checks: tuple[CheckResult, ...]

    def first_failure(self) -> CheckResult | None:
        """The first failing check."""
        return next((c for c in self.checks if c.ok is False), None)


@dataclass(frozen=True)
class EpisodeOutcome:
    """Measured outcomes of every sub-task and the first failed one."""

    subtasks: tuple[SubtaskOutcome, ...]
    failed_subtask: int | None
    uncomputable: tuple[str, ...] = ()  # rules that could not be evaluated on this recording

    @property
    def failure_message(self) -> str | None:
        """What the frames show at the failed sub-task."""
        if self.failed_subtask is None:
            return None
        check = self.subtasks[self.failed_subtask].first_failure()
        return check.message if check else None

    def to_json(self) -> str:
        """Compact JSON (stored as ``EpisodeRecord.outcome``)."""
        return json.dumps({
            "failed_subtask": self.failed_subtask,
            "subtasks": [{"k": s.k, "ok": s.ok, "checks": [asdict(c) for c in s.checks]} for s in self.subtasks],
            "uncomputable": list(self.uncomputable),
        }, sort_keys=True, separators=(",", ":"), default=float)



_RESTING = ("on_top", "inside", "on_table")  # success leaves that say a body was placed somewhere


def _resting_body(leaf: dict[str, Any]) -> str | None:
    (name, args), = leaf.items()
    return args.get("object") if name in _RESTING else None


def _rests_after(rec: Recording, leaf: dict[str, Any], body: str, last: int, initial: dict[str, np.ndarray], *,
                 geometry: dict[str, Any]) -> tuple[bool, str]:
    """A placement a finger still touches at ``last``: (whether it holds, untouched, within the settle window;
    the words for a body left hanging on the fingers)."""
    end = min(last + TERM_SETTLE_STEPS, rec.final_step)
    for later in range(last + 8, end + 1, 8):
        if body in rec.contacts("finger", later - 7, later):
            continue
        presses = {b: s for b, s in rec.press_steps.items() if s <= later}
        if evaluate(leaf, PredicateContext(RecordedScene(rec, geometry, later), initial, presses)):  # type: ignore[arg-type]
            return True, ""
    name = describe(rec.task, body)
    if rec.carried_by_contact(body, last, end):
        rise = float(rec.pose(body, end)[0][2] - rec.pose(body, last)[0][2])
        return False, f"the {name} stayed caught on the gripper's fingers and rose {fmt_m(rise)} with them"
    if body in rec.contacts("finger", end, end):
        return False, f"the {name} was still propped up by the gripper's fingers, not resting on its own"
    return False, term_message(rec.task, leaf, RecordedScene(rec, geometry, end), rec, initial)[0]


def _check(rule: Rule, k: int, rec: Recording, scene: RecordedScene, initial: dict[str, np.ndarray],
           presses: dict[str, int], achieved: dict[str, int] | None = None) -> CheckResult:
    achieved = achieved if achieved is not None else {}
    task = rec.task
    kf = rec.keyframes[k]
    first, last = int(kf["step_index"]), scene.step
    if rule.kind == "reach":
        reached, expected = np.array(kf["reached_pos"], float), np.array(kf["expected_pos"], float)
        delta = reached - expected
        dist = float(np.linalg.norm(delta))
        angle = quat_angle(np.array(kf["reached_quat"], float), np.array(kf["expected_quat"], float))
        measured = {"distance_m": dist, "angle_rad": angle, "delta_m": delta.tolist()}
        if dist <= rule.tolerance_m and angle <= REACH_TOLERANCE_RAD:
            return CheckResult("reach", True, "", measured)
        commanded = np.array(kf["target_pos"], float)
        stopped = float(np.linalg.norm(reached - commanded)) > rule.tolerance_m  # the physics stopped it
        touched = rec.contacts("finger", first, last) | rec.contacts("arm", first, last)
        if dist > rule.tolerance_m:
            msg = f"the gripper ended {fmt_m(dist)} {direction_words(delta)} its target"
            blockers = sorted(touched - {"table"})
            if stopped and blockers:
                msg += ", stopped by the " + " and the ".join(describe(task, b) for b in blockers)
            elif stopped and "table" in touched:
                msg += ", stopped by the table"
            if angle > REACH_TOLERANCE_RAD:
                msg += f", turned {math.degrees(angle):.0f} degrees from the right orientation"
        else:
            msg = f"the gripper was turned {math.degrees(angle):.0f} degrees from the orientation it needed"
        return CheckResult("reach", False, msg, measured)
    if rule.kind == "closed":
        fingers = rec.q[rec.row(last), 7:9]
        ok = bool(np.all(fingers < CLOSED_FINGER_M))
        return CheckResult("closed", ok, "" if ok else "the gripper's fingers stayed open", {"fingers_m": fingers.tolist()})
    if rule.kind in ("holds", "released"):
        if rec.held is None:
            return CheckResult(f"{rule.kind}:{rule.body}", None, "held body not recorded")
        held = rec.held_at(last)
        name = describe(task, rule.body or "")
        if rule.body in {f.name for f in task.fixtures}:
            name += "'s handle"
        if rule.kind == "released":
            if held is not None:
                return CheckResult(f"released:{rule.body}", False, f"the gripper still held the {name} after opening",
                                   {"held_by": "attach"})
            after = min(last + TERM_SETTLE_STEPS, rec.final_step)
            if rec.carried_by_contact(rule.body or "", last, after):
                rise = float(rec.pose(rule.body or "", after)[0][2] - rec.pose(rule.body or "", last)[0][2])
                return CheckResult(f"released:{rule.body}", False,
                                   f"the {name} stayed caught on the gripper's fingers after they opened and rose "
                                   f"{fmt_m(rise)} with them", {"held_by": "contact", "rise_m": rise})
            return CheckResult(f"released:{rule.body}", True, "", {"held_by": None})
        if held == rule.body:
            return CheckResult(f"holds:{rule.body}", True, "", {"held_by": "attach"})
        if held is None and rec.carried_by_contact(rule.body or "", first, last):
            # No grasp constraint, but the fingers carried it (friction, a hooked ring): a person sees it held.
            return CheckResult(f"holds:{rule.body}", True, "", {"held_by": "contact"})
        if held is not None:
            return CheckResult(f"holds:{rule.body}", False, f"the gripper held the {describe(task, held)} instead of the {name}")
        ever = rec.held is not None and any(h == rule.body for h in rec.held[rec.row(first):rec.row(last) + 1])
        if ever or (k > 0 and rule.body in (rec.held_at(int(kf["step_index"]) - 1),)):
            if rec.slip_step is not None and first <= rec.slip_step <= last:
                return CheckResult(f"holds:{rule.body}", False, f"the {name} slipped out of the gripper as it moved",
                                   {"slip_step": rec.slip_step})
            return CheckResult(f"holds:{rule.body}", False, f"the {name} fell out of the gripper")
        touching = rule.body in rec.contacts("finger", first, last)
        msg = (f"the fingers touched the {name} but closed without holding it" if touching
               else f"the gripper closed without holding the {name}")
        if kf.get("gripper_action") != "close":  # no close was commanded here (dropped, or another step ran)
            msg = f"the fingers stayed open and did not hold the {name}"
        return CheckResult(f"holds:{rule.body}", False, msg)
    if rule.kind in ("term", "keeps", "invariant"):
        assert rule.expr is not None
        leaf = rule.expr
        (pname, _), = leaf.items()
        needs_held = pname in ("on_top", "inside", "on_table") and rec.held is None
        ctx = PredicateContext(scene, initial, presses)  # type: ignore[arg-type]
        ok = evaluate(leaf, ctx)
        resting = _resting_body(leaf)
        rest_msg = ""
        if ok and resting is not None and resting in rec.contacts("finger", last, last):
            # Placed means resting: true only once no finger touches it and it still holds, within the settle window.
            ok, rest_msg = _rests_after(rec, leaf, resting, last, initial, geometry=scene.bodies)
        if not ok and rule.kind == "term" and not rest_msg:
            # It may come true on its own shortly after (a pushed lid falls shut), but not by a later touch.
            geometry = scene.bodies
            term_bodies = set(bodies_in(leaf))
            touching = bool(term_bodies & (rec.contacts("finger", last, last) | rec.contacts("arm", last, last)))
            for later in range(last + 8, min(last + TERM_SETTLE_STEPS, rec.final_step) + 1, 8):
                now = bool(term_bodies & (rec.contacts("finger", later - 7, later) | rec.contacts("arm", later - 7, later)))
                if now and not touching:
                    break
                touching = now
                later_presses = {b: s for b, s in rec.press_steps.items() if s <= later}
                if evaluate(leaf, PredicateContext(RecordedScene(rec, geometry, later), initial, later_presses)):  # type: ignore[arg-type]
                    ok = True
                    break
        label = f"{rule.kind}:{leaf_name(leaf)}"
        if ok:
            return CheckResult(label, True, "")
        if needs_held:
            return CheckResult(label, None, "held body not recorded")
        if rest_msg:
            return CheckResult(label, False, rest_msg, {"held_by": "contact"})
        msg, measured = term_message(task, leaf, scene, rec, initial)
        if rule.kind == "keeps" and achieved.get(f"term:{leaf_name(leaf)}") is not None:
            # Only said when the earlier sub-task's own check measured it true.
            msg += ", although an earlier sub-task had achieved it"
            measured = {**measured, "achieved_at": achieved[f"term:{leaf_name(leaf)}"]}
        return CheckResult(label, False, msg, measured)
    if rule.kind == "undisturbed":
        assert rule.body is not None
        pos, _ = scene.body_pose(rule.body)
        moved = float(np.linalg.norm(pos - initial[rule.body]))
        ok = moved <= DISTURBED_M
        by = rec.contacts("arm", first, last) | rec.contacts("finger", first, last)
        who = "the arm" if rule.body in by else "something"
        msg = "" if ok else f"{who} knocked the {describe(task, rule.body)} {fmt_m(moved)} out of place"
        return CheckResult(f"undisturbed:{rule.body}", ok, msg, {"moved_m": moved})
    raise ValueError(f"unknown rule kind {rule.kind!r}")


def measure(rec: Recording) -> EpisodeOutcome:
    """Evaluate every keyframe's expected effects on a recording."""
    task = rec.task
    geometry = body_geometry(task)
    rules = expected_effects(task)
    start = rec.initial_step()
    initial = {n: rec.pose(n, start)[0] for n in rec.objects}
    subtasks: list[SubtaskOutcome] = []
    achieved: dict[str, int] = {}  # term rule -> the sub-task whose check measured it true
    uncomputable: set[str] = set()
    n = len(rec.keyframes)
    for k in range(n):
        end = rec.final_step if k == n - 1 else int(rec.keyframes[k]["end_step"])
        scene = RecordedScene(rec, geometry, end)
        presses = {b: s for b, s in rec.press_steps.items() if s <= end}
        checks = tuple(_check(rule, k, rec, scene, initial, presses, achieved) for rule in rules[k])
        for c in checks:
            if c.rule.startswith("term:") and c.ok:
                achieved.setdefault(c.rule, k)
        uncomputable.update(c.rule for c in checks if c.ok is None)
        subtasks.append(SubtaskOutcome(k, all(c.ok is not False for c in checks), checks))
    failed = next((s.k for s in subtasks if not s.ok), None)
    return EpisodeOutcome(tuple(subtasks), failed, tuple(sorted(uncomputable)))
