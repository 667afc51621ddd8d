"""Measured outcomes: what each sub-task achieved, read from the recorded state of an episode.

Every keyframe of a task has an expected effect that follows from the task file alone
(:func:`expected_effects`):

* ``reach``: the grasp point ends within a tolerance of the keyframe's target (the task file's
  keyframe k, resolved when it starts), for motions whose effect is not measured otherwise;
* ``holds``: after closing on a graspable body (an object's centre, a drawer or lid handle) the hand
  holds it, and keeps holding it through the keyframes that carry it;
* ``closed``: a close in free space closes the fingers;
* ``released``: an open after carrying lets the body go;
* success terms: each leaf of the success predicate becomes expected at one keyframe (the release of
  the object it is about, the last keyframe anchored on the fixture or button it names, the last
  carrying keyframe for ``lifted``) and must stay true from then on; negated leaves (``not``) must
  hold from the start;
* ``undisturbed``: bodies the task never touches (no keyframe anchor, no positive success term)
  stay within 2 cm of where they started.

:func:`measure` evaluates these rules on a :class:`Recording` (built from a live rollout by the
generator, or from a shard's Parquet files by ``failatlas check``) at the end step of every
keyframe (the last sub-task at the settled final step, the state frame K shows). The failed
sub-task is the first one with a failing rule. Rules that need a quantity the recording lacks
(older datasets did not record the held body) are reported as not computable, never as passing.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from failgen_core.sim import assets
from failgen_core.tasks.predicates import (
    PredicateContext,
    bodies_in,
    evaluate,
    rotation_matrix,
)
from failgen_core.tasks.schema import TaskSpec

REACH_TOLERANCE_M = 0.02  # default position tolerance of the reach rule
REACH_TOLERANCE_RAD = 0.35  # orientation tolerance of the reach rule (20 degrees)
GRASP_OFFSET_M = 0.02  # a close within this distance of an object's centre is a grasp of it
CLOSED_FINGER_M = 0.006  # each finger nearer than this to the centre line: the gripper is closed
DISTURBED_M = 0.02  # an untouched body that moved further than this was disturbed
UNEXPLAINED_M = 0.08  # a perturbed keyframe ending further than this from both its commanded and its
# expected pose with no contact that could have stopped it is an unexplainable rollout
GRASPABLE_FIXTURE_POINTS = ("handle", "knob")
TERM_SETTLE_STEPS = 120  # a success term may come true this long after its keyframe ends (a pushed lid falls shut)


# --------------------------------------------------------------------------------------------- recording
@dataclass
class _BodyGeometry:
    """The geometry predicates read from a body (a subset of :class:`~failgen_core.sim.world.Body`)."""

    name: str
    kind: str
    description: str
    half_extents: tuple[float, float, float]
    points: dict[str, float] = field(default_factory=dict)
    is_fixture: bool = False
    joint: int | None = None


def body_geometry(task: TaskSpec) -> dict[str, _BodyGeometry]:
    """Geometry of every body of a task, from the task file and the fixture builders."""
    out: dict[str, _BodyGeometry] = {}
    for obj in task.objects:
        if obj.shape == "box":
            half = (obj.size[0] / 2, obj.size[1] / 2, obj.size[2] / 2)
        elif obj.shape == "cylinder":
            half = (obj.size[0], obj.size[0], obj.size[1] / 2)
        else:
            half = (obj.size[0],) * 3
        out[obj.name] = _BodyGeometry(obj.name, obj.shape, obj.description, half)
    builders = assets.FIXTURE_BUILDERS
    for fx in task.fixtures:
        _, points = builders[fx.kind](assets.rgba(fx.color))
        joint = 0 if fx.kind in ("drawer", "lidbox", "button") else None
        out[fx.name] = _BodyGeometry(fx.name, fx.kind, fx.description, (0.0, 0.0, 0.0), points, True, joint)
    return out


@dataclass
class Recording:
    """The recorded state of one episode, as outcome rules read it.

    ``held`` and the contact lists are ``None`` when the recording lacks them (datasets written
    before generator 0.2); object poses may be strided (older datasets kept every 4th step): a
    query at step s reads the last pose recorded at or before s.
    """

    task: TaskSpec
    keyframes: list[dict[str, Any]]  # KeyframeRecord fields (k, reached_pos, expected_pos, end_step, ...)
    step: np.ndarray  # (n,) simulation step of each steps row
    q: np.ndarray  # (n, 9)
    held: list[str | None] | None  # per steps row
    finger_contacts: list[str] | None
    arm_contacts: list[str] | None
    held_contacts: list[str] | None
    objects: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]  # name -> steps, pos, quat, joint
    press_steps: dict[str, int]  # button -> first pressed step
    slip_step: int | None = None

    @property
    def final_step(self) -> int:
        """The last recorded step (the settled end state, frame K)."""
        return int(self.step[-1])

    def row(self, step: int) -> int:
        """Index of the steps row at (or last before) ``step``."""
        return max(0, int(np.searchsorted(self.step, step, side="right")) - 1)

    def held_at(self, step: int) -> str | None:
        """The held body after ``step`` (raises if not recorded)."""
        assert self.held is not None
        return self.held[self.row(step)]

    def pose(self, name: str, step: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Position, quaternion and joint of a body at (or last before) ``step``."""
        steps, pos, quat, joint = self.objects[name]
        i = max(0, int(np.searchsorted(steps, step, side="right")) - 1)
        return pos[i].astype(float), quat[i].astype(float), float(joint[i])

    def initial_step(self) -> int:
        """The step of frame 0: just before keyframe 0 starts."""
        return int(self.keyframes[0]["step_index"]) - 1 if self.keyframes else int(self.step[0])

    def contacts(self, which: str, first: int, last: int) -> set[str]:
        """Bodies in ``which`` contacts ("finger", "arm", "held") at any step in [first, last]."""
        col = {"finger": self.finger_contacts, "arm": self.arm_contacts, "held": self.held_contacts}[which]
        if col is None:
            return set()
        a, b = self.row(first), self.row(last)
        out: set[str] = set()
        for text in col[a:b + 1]:
            if text:
                out.update(text.split(","))
        return out


class RecordedScene:
    """A :class:`~failgen_core.tasks.predicates.SceneState` of one recorded step."""

    def __init__(self, rec: Recording, geometry: dict[str, _BodyGeometry], step: int) -> None:
        self.rec = rec
        self.bodies = geometry
        self.step = step
        held = rec.held_at(step) if rec.held is not None else None
        self.attached = (held, -1) if held else None

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat, _ = self.rec.pose(name, self.step)
        return pos, quat

    def link_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        pos, quat, joint = self.rec.pose(name, self.step)
        if self.bodies[name].kind == "drawer":  # prismatic along the cabinet's -x, link frame = base at q = 0
            return pos + rotation_matrix(quat) @ np.array([-joint, 0.0, 0.0]), quat
        return pos, quat

    def joint_position(self, name: str) -> float:
        return self.rec.pose(name, self.step)[2]


# --------------------------------------------------------------------------------------------- rules
@dataclass(frozen=True)
class Rule:
    """One expected effect of a keyframe, derived from the task file."""

    kind: str  # reach, holds, closed, released, term, keeps, invariant, undisturbed
    body: str | None = None  # the body the rule is about
    expr: dict[str, Any] | None = None  # success leaf (term / keeps / invariant)
    tolerance_m: float = REACH_TOLERANCE_M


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


def _leaf_name(expr: dict[str, Any]) -> str:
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
    names = {o.name for o in task.objects}
    if kf.anchor in names:
        near = kf.point == "center" and math.hypot(*kf.offset) <= GRASP_OFFSET_M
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
        grasp = graspable(task, k)
        has_term = any(r.kind == "term" for r in terms[k])
        if grasp is not None:
            own.append(Rule("holds", body=grasp))
        elif kf.gripper == "close":
            own.append(Rule("closed"))
        elif held[k] is not None:
            own.append(Rule("holds", body=held[k]))
        if kf.gripper == "open" and k > 0 and held[k - 1] is not None:
            own.append(Rule("released", body=held[k - 1]))
        if grasp is None and not has_term:
            tol = kf.reach_tolerance_m if kf.reach_tolerance_m is not None else REACH_TOLERANCE_M
            own.append(Rule("reach", tolerance_m=tol))
        own.extend(terms[k])
        own.extend(invariants)
        own.extend(Rule("undisturbed", body=b) for b in untouched)
        rules.append(own)
    return rules


# --------------------------------------------------------------------------------------------- evaluation
def _fmt_m(d: float) -> str:
    cm = abs(d) * 100
    return f"{cm:.1f} cm" if cm < 10 else f"{cm:.0f} cm"


def _direction_words(delta: np.ndarray) -> str:
    """The dominant direction of an offset in the robot's frame (x forward, y left, z up)."""
    axis = int(np.argmax(np.abs(delta)))
    positive = delta[axis] >= 0
    return [("beyond", "short of"), ("to the left of", "to the right of"), ("above", "below")][axis][0 if positive else 1]


def _describe(task: TaskSpec, name: str) -> str:
    return task.description_of(name) if name in task.body_names else name


def _quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    dot = abs(float(np.dot(a / np.linalg.norm(a), b / np.linalg.norm(b))))
    return 2.0 * math.acos(min(1.0, dot))


def _term_message(task: TaskSpec, leaf: dict[str, Any], scene: RecordedScene, rec: Recording,
                  initial: dict[str, np.ndarray]) -> tuple[str, dict[str, Any]]:
    """Words and numbers for a success leaf that is false."""
    (name, args), = leaf.items()
    d = _describe
    if name == "not":
        (inner, iargs), = args.items()
        if inner == "pressed":
            return f"the {d(task, iargs['button'])} was pressed", {}
        if inner == "lifted":
            obj = iargs["object"]
            rise = float(scene.body_pose(obj)[0][2] - initial[obj][2])
            return f"the {d(task, obj)} was lifted {_fmt_m(rise)}", {"rise_m": rise}
        return "a condition the task forbids came true", {}
    if name in ("joint_above", "joint_below"):
        fx = args["fixture"]
        q = scene.joint_position(fx)
        unit = "rad" if scene.bodies[fx].kind == "lidbox" else "m"
        word = "opened" if name == "joint_above" else "is still open"
        value = f"{q:.2f} rad" if unit == "rad" else _fmt_m(q)
        need = f"{args['value']:.2f} rad" if unit == "rad" else _fmt_m(args["value"])
        if name == "joint_above":
            return f"the {d(task, fx)} {word} only {value} (it needed {need})", {"joint": q}
        return f"the {d(task, fx)} {word} by {value} (it needed less than {need})", {"joint": q}
    if name == "pressed":
        b = args["button"]
        travel = scene.bodies[b].points.get("travel", 1.0)
        frac = max(0.0, scene.joint_position(b) / travel) if travel else 0.0
        return f"the {d(task, b)} was not pressed down", {"travel_fraction": frac}
    if name == "pressed_in_order":
        return "the buttons were not pressed in the right order", {}
    obj = args.get("object")
    if obj is None:
        return f"{name} did not hold", {}
    pos, _ = scene.body_pose(obj)
    if name == "lifted":
        rise = float(pos[2] - initial[obj][2])
        return f"the {d(task, obj)} was only {_fmt_m(rise)} above where it started", {"rise_m": rise}
    if scene.attached is not None and scene.attached[0] == obj:
        return f"the {d(task, obj)} was still in the gripper", {}
    if name in ("on_top", "inside", "near"):
        other = args.get("support") or args.get("container") or args.get("target")
        opos, _ = scene.body_pose(other)
        horiz = math.hypot(pos[0] - opos[0], pos[1] - opos[1])
        word = {"on_top": "on", "inside": "inside", "near": "on"}[name]
        return (f"the {d(task, obj)} ended {_fmt_m(horiz)} from the centre of the {d(task, other)}, not {word} it",
                {"distance_m": horiz, "height_m": float(pos[2] - opos[2])})
    if name == "upright":
        return f"the {d(task, obj)} fell over", {}
    return f"the {d(task, obj)} did not end up as the task needs ({name})", {}


def _check(rule: Rule, k: int, rec: Recording, scene: RecordedScene, initial: dict[str, np.ndarray],
           presses: dict[str, int]) -> CheckResult:
    task = rec.task
    kf = rec.keyframes[k]
    first, last = int(kf["step_index"]), scene.step
    if rule.kind == "reach":
        reached, expected = np.array(kf["reached_pos"], float), np.array(kf["expected_pos"], float)
        delta = reached - expected
        dist = float(np.linalg.norm(delta))
        angle = _quat_angle(np.array(kf["reached_quat"], float), np.array(kf["expected_quat"], float))
        measured = {"distance_m": dist, "angle_rad": angle, "delta_m": delta.tolist()}
        if dist <= rule.tolerance_m and angle <= REACH_TOLERANCE_RAD:
            return CheckResult("reach", True, "", measured)
        commanded = np.array(kf["target_pos"], float)
        stopped = float(np.linalg.norm(reached - commanded)) > rule.tolerance_m  # the physics stopped it
        touched = rec.contacts("finger", first, last) | rec.contacts("arm", first, last)
        if dist > rule.tolerance_m:
            msg = f"the gripper ended {_fmt_m(dist)} {_direction_words(delta)} its target"
            blockers = sorted(touched - {"table"})
            if stopped and blockers:
                msg += ", stopped by the " + " and the ".join(_describe(task, b) for b in blockers)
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
        name = _describe(task, rule.body or "")
        if rule.body in {f.name for f in task.fixtures}:
            name += "'s handle"
        if rule.kind == "released":
            ok = held is None
            return CheckResult(f"released:{rule.body}", ok, "" if ok else f"the gripper still held the {name} after opening")
        if held == rule.body:
            return CheckResult(f"holds:{rule.body}", True, "")
        if held is not None:
            return CheckResult(f"holds:{rule.body}", False, f"the gripper held the {_describe(task, held)} instead of the {name}")
        ever = rec.held is not None and any(h == rule.body for h in rec.held[rec.row(first):rec.row(last) + 1])
        if ever or (k > 0 and rule.body in (rec.held_at(int(kf["step_index"]) - 1),)):
            if rec.slip_step is not None and first <= rec.slip_step <= last:
                return CheckResult(f"holds:{rule.body}", False, f"the {name} slipped out of the gripper as it moved",
                                   {"slip_step": rec.slip_step})
            return CheckResult(f"holds:{rule.body}", False, f"the {name} fell out of the gripper")
        touching = rule.body in rec.contacts("finger", first, last)
        msg = (f"the fingers touched the {name} but closed without holding it" if touching
               else f"the gripper closed without holding the {name}")
        if task.keyframes[k].gripper == "close" and kf.get("gripper_action") == "none":
            msg = f"the fingers stayed open and did not hold the {name}"
        return CheckResult(f"holds:{rule.body}", False, msg)
    if rule.kind in ("term", "keeps", "invariant"):
        assert rule.expr is not None
        leaf = rule.expr
        (pname, _), = leaf.items()
        needs_held = pname in ("on_top", "inside", "on_table") and rec.held is None
        ctx = PredicateContext(scene, initial, presses)  # type: ignore[arg-type]
        ok = evaluate(leaf, ctx)
        if not ok and rule.kind == "term":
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
        label = f"{rule.kind}:{_leaf_name(leaf)}"
        if ok:
            return CheckResult(label, True, "")
        if needs_held:
            return CheckResult(label, None, "held body not recorded")
        msg, measured = _term_message(task, leaf, scene, rec, initial)
        if rule.kind == "keeps":
            msg += ", although an earlier sub-task had achieved it"
        return CheckResult(label, False, msg, measured)
    if rule.kind == "undisturbed":
        assert rule.body is not None
        pos, _ = scene.body_pose(rule.body)
        moved = float(np.linalg.norm(pos - initial[rule.body]))
        ok = moved <= DISTURBED_M
        by = rec.contacts("arm", first, last) | rec.contacts("finger", first, last)
        who = "the arm" if rule.body in by else "something"
        msg = "" if ok else f"{who} knocked the {_describe(task, rule.body)} {_fmt_m(moved)} out of place"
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
    uncomputable: set[str] = set()
    n = len(rec.keyframes)
    for k in range(n):
        end = rec.final_step if k == n - 1 else int(rec.keyframes[k]["end_step"])
        scene = RecordedScene(rec, geometry, end)
        presses = {b: s for b, s in rec.press_steps.items() if s <= end}
        checks = tuple(_check(rule, k, rec, scene, initial, presses) for rule in rules[k])
        uncomputable.update(c.rule for c in checks if c.ok is None)
        subtasks.append(SubtaskOutcome(k, all(c.ok is not False for c in checks), checks))
    failed = next((s.k for s in subtasks if not s.ok), None)
    return EpisodeOutcome(tuple(subtasks), failed, tuple(sorted(uncomputable)))


# --------------------------------------------------------------------------------------------- validity
def invalid_reason(rec: Recording, failure_type: str, params: dict[str, Any], injected_k: int) -> str | None:
    """Why a failure rollout is not a meaningful example of its type (a discard reason), or None.

    * slip: it must fire while an object is held and off its support (``slip_not_fired`` when it never
      could during its keyframe, ``slip_nothing_held`` / ``slip_before_lift`` for a recording whose
      slip fired anyway);
    * wrong_object: the alternative must not be the body in the hand (``wrong_object_held``);
    * every perturbed keyframe: ending far from both its commanded and its expected pose without a
      contact that stopped it is unexplainable (``unexplained_motion``).
    """
    if failure_type == "slip":
        if rec.slip_step is None:
            return "slip_not_fired"
        if rec.held is not None:
            # The row of the slip step was recorded just before the release, in the same step.
            held = rec.held_at(rec.slip_step)
            if held is None:
                return "slip_nothing_held"
            if rec.held_contacts is not None and rec.held_contacts[rec.row(rec.slip_step)]:
                return "slip_before_lift"
    if failure_type == "wrong_object" and rec.held is not None:
        alternative = params.get("alternative")
        listed = params.get("keyframes") or []
        first = min(listed) if listed else None  # later keyframes may legitimately carry the alternative
        if first is not None and first < len(rec.keyframes) and \
                rec.held_at(int(rec.keyframes[first]["step_index"]) - 1) == alternative:
            return "wrong_object_held"
    for kf in rec.keyframes:
        if not kf.get("perturbed"):
            continue
        reached = np.array(kf["reached_pos"], float)
        far = min(float(np.linalg.norm(reached - np.array(kf["target_pos"], float))),
                  float(np.linalg.norm(reached - np.array(kf["expected_pos"], float))))
        if far > UNEXPLAINED_M and rec.finger_contacts is not None:
            touched = (rec.contacts("finger", int(kf["step_index"]), int(kf["end_step"]))
                       | rec.contacts("arm", int(kf["step_index"]), int(kf["end_step"])))
            if not touched:
                return "unexplained_motion"
    return None


def realised_perturbation(rec: Recording, failure_type: str, injected_k: int) -> dict[str, Any]:
    """What the perturbed keyframe really did: the reached offset from its expected pose, per axis."""
    if not 0 <= injected_k < len(rec.keyframes):
        return {}
    kf = rec.keyframes[injected_k]
    reached, expected = np.array(kf["reached_pos"], float), np.array(kf["expected_pos"], float)
    out: dict[str, Any] = {"reached_offset_m": [round(float(v), 4) for v in reached - expected]}
    from failgen_core.failures.types import FAILURE_CLASSES

    rq, eq = np.array(kf["reached_quat"], float), np.array(kf["expected_quat"], float)
    out["angle_rad"] = round(_quat_angle(rq, eq), 4)
    if failure_type in FAILURE_CLASSES:
        out.update(FAILURE_CLASSES[failure_type].describe_outcome(reached - expected, rq, eq))
    return out


def recording_from_rollout(rollout: Any) -> Recording:
    """A :class:`Recording` of a live rollout, with the float precision its Parquet files keep."""
    obj = rollout.objects
    names = np.array(obj["object"])
    objects: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    for name in dict.fromkeys(obj["object"]):
        sel = names == name
        objects[name] = (obj["step"][sel], obj["pos"][sel].astype(np.float32), obj["quat"][sel].astype(np.float32),
                         obj["joint"][sel].astype(np.float32))
    f32 = ("nominal_pos", "nominal_quat", "target_pos", "target_quat", "reached_pos", "reached_quat",
           "expected_pos", "expected_quat")
    keyframes = [{k: (tuple(float(np.float32(x)) for x in v) if k in f32 else v) for k, v in kf.items()}
                 for kf in rollout.keyframes]
    steps = rollout.steps
    return Recording(
        task=rollout.task, keyframes=keyframes, step=steps["step"], q=steps["q"].astype(np.float32),
        held=list(steps["held"]), finger_contacts=list(steps["finger_contacts"]),
        arm_contacts=list(steps["arm_contacts"]), held_contacts=list(steps["held_contacts"]),
        objects=objects, press_steps=dict(rollout.scene.get("press_steps", {})), slip_step=rollout.slip_step,
    )


__all__ = [
    "CheckResult", "EpisodeOutcome", "Recording", "Rule", "SubtaskOutcome", "body_geometry", "expected_effects",
    "graspable", "holding", "invalid_reason", "measure", "realised_perturbation", "recording_from_rollout",
]
