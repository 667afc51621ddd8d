"""Primitive recipes: parameterised sub-task sequences that the composer chains into task files.

A recipe turns its parameters and the task's bodies into keyframes (with 1-3 sub-task
paraphrases each), success terms, the scene changes it needs (a placement, a starting joint
position, a friction) and hints for the failure config (which of its keyframes grasp, carry or
place). Offsets are the ones the hand-written library measured to work; heights follow the
bodies' sizes. Recipes know nothing of YAML files; :mod:`failgen_core.tasks.compose` does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from failgen_core.errors import FailAtlasError
from failgen_core.sim import shapes

PI = 3.14159265
HALF_PI = 1.5707963
FREE_SHAPES = ("box", "cylinder", "sphere", "mug", "ring", "lshape")
SUPPORT_SHAPES = ("box", "cylinder", "sphere")  # free bodies whose top face holds another (see predicates)


@dataclass(frozen=True)
class BodyInfo:
    """What a recipe may know of a body: its name, kind (shape or fixture kind), size, words."""

    name: str
    kind: str
    size: tuple[float, ...] = ()
    description: str = ""
    joint: float = 0.0

    @property
    def is_free(self) -> bool:
        """A free object (a primitive or a generated mesh shape)."""
        return self.kind in FREE_SHAPES

    @property
    def half_height(self) -> float:
        """Half the object's height as it rests (m)."""
        if self.kind in FREE_SHAPES:
            return shapes.rest_extent(self.kind, self.size)[0]
        return 0.0

    @property
    def grasp_xy(self) -> tuple[float, float]:
        """Where the hand closes on the object, in its yaw frame: a ring is pinched at its rim (+y)."""
        rim = shapes.grasp_radius(self.kind, self.size) if self.kind in FREE_SHAPES else 0.0
        return (0, _r(rim)) if rim else (0, 0)  # ints: composed files keep writing [0, 0, z]

    @property
    def grasp_z(self) -> float:
        """Where the hand closes on the object, above its centre (tall pegs: near the top)."""
        if self.kind == "cylinder":
            return 0.018 if self.size[1] > 0.08 else 0.005  # within the outcome rules' 2 cm grasp radius
        return 0.0


class RecipeError(FailAtlasError, ValueError):
    """A recipe step that does not fit the task (wrong body kind, unknown body); names the parameter."""

    def __init__(self, param: str, message: str) -> None:
        super().__init__(message)
        self.param = param


@dataclass
class StepPlan:
    """What one recipe step contributes to a task."""

    keyframes: list[dict[str, Any]]
    success: list[tuple[str, dict[str, Any]]]  # (subject body, predicate); a later step on the subject replaces it
    words: list[str]  # the success condition in words, per success term
    subject: str  # the body the step acts on (what a wrong-object failure re-anchors)
    roles: dict[str, list[int]] = field(default_factory=dict)  # grasp/carry/place/contact -> local keyframe indices
    placements: dict[str, dict[str, Any]] = field(default_factory=dict)  # body -> place it needs
    joints: dict[str, float] = field(default_factory=dict)  # fixture -> starting joint (when first used)
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)  # object -> field changes (friction)
    order_matters: bool = False


class _Params(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _kf(anchor: str, subtask: list[str], **kw: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"anchor": anchor}
    out.update({k: v for k, v in kw.items() if v is not None})
    out["subtask"] = subtask
    return out


def _r(v: float) -> float:
    return round(float(v), 4)


def _need(bodies: dict[str, BodyInfo], param: str, name: str, kinds: tuple[str, ...]) -> BodyInfo:
    if name not in bodies:
        raise RecipeError(param, f"unknown body {name!r}; the task has {', '.join(bodies) or 'no bodies'}")
    body = bodies[name]
    if body.kind not in kinds:
        raise RecipeError(param, f"{name!r} is a {body.kind}; expected one of {', '.join(kinds)}")
    return body


# ----------------------------------------------------------------------------- pick and place
class PickParams(_Params):
    """approach-grasp-lift."""

    object: str
    lift_m: float = Field(default=0.12, ge=0.05, le=0.2)


def pick(p: PickParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Move above the object (gripper open), grasp it, lift it: 3 keyframes."""
    o = _need(bodies, "object", p.object, FREE_SHAPES)
    d = o.description
    gx, gy = o.grasp_xy
    kfs = [
        _kf(o.name, [f"move above the {d}", f"hover over the {d}"], offset=[gx, gy, 0.1], orient="world",
            gripper="open"),
        _kf(o.name, [f"grasp the {d}", f"pick up the {d}"], offset=[gx, gy, _r(o.grasp_z)], gripper="close"),
        _kf(o.name, [f"lift the {d}", f"raise the {d}"], offset=[gx, gy, _r(p.lift_m + o.grasp_z)]),
    ]
    return StepPlan(kfs, [(o.name, {"lifted": {"object": o.name, "height_m": _r(p.lift_m - 0.04)}})],
                    [f"the {d} is lifted at least {p.lift_m - 0.04:.2f} m"], o.name,
                    roles={"grasp": [1], "carry": [2], "approach": [0]})


class PlaceParams(_Params):
    """carry-and-place on / in / beside a target (the object is held: a pick step comes first)."""

    object: str
    target: str
    carry_m: float = Field(default=0.12, ge=0.06, le=0.2)


def place_on(p: PlaceParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Carry the held object above the target, set it down on the target's top, retreat: 3 keyframes."""
    o = _need(bodies, "object", p.object, FREE_SHAPES)
    t = _need(bodies, "target", p.target, (*SUPPORT_SHAPES, "plate", "shelf"))
    d, td = o.description, t.description
    low = o.half_height + 0.006 + o.grasp_z
    gx, gy = o.grasp_xy
    kfs = [
        _kf(t.name, [f"carry the {d} above the {td}", f"move the {d} over the {td}"], point="top",
            offset=[gx, gy, _r(p.carry_m + low)]),
        _kf(t.name, [f"place the {d} on the {td} and release it", f"set the {d} down on the {td}"], point="top",
            offset=[gx, gy, _r(low)], gripper="open"),
        _kf("gripper", ["move the gripper up", f"retreat from the {td}"], offset=[0, 0, 0.1]),
    ]
    success = [(o.name, {"on_top": {"object": o.name, "support": t.name}})]
    words = [f"the {d} rests on the {td}, released"]
    if o.kind in ("cylinder", "mug"):
        success.append((o.name + ":upright", {"upright": {"object": o.name}}))
        words.append(f"the {d} stands upright")
    return StepPlan(kfs, success, words, o.name, roles={"carry": [0], "place": [1]}, order_matters=True)


def place_in(p: PlaceParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Carry the held object above a container (tray, open box, open drawer, socket), lower it in, retreat."""
    o = _need(bodies, "object", p.object, FREE_SHAPES)
    t = _need(bodies, "target", p.target, ("tray", "lidbox", "drawer", "socket"))
    d, td = o.description, t.description
    gz = o.grasp_z
    gx, gy = o.grasp_xy
    if t.kind == "tray":
        above = _kf(t.name, [f"carry the {d} above the {td}", f"move the {d} over the {td}"], point="interior",
                    offset=[gx, gy, _r(p.carry_m + gz)])
        down = _kf(t.name, [f"lower the {d} into the {td} and release it", f"drop the {d} in the {td}"],
                   point="interior",
                   offset=[gx, gy, _r((0.035 if o.kind in SUPPORT_SHAPES else o.half_height + 0.012) + gz)],
                   gripper="open")
        up = 0.1
    elif t.kind == "lidbox":
        above = _kf(t.name, [f"carry the {d} above the {td}", f"move the {d} over the open {td}"], point="interior",
                    offset=[-0.012, 0, _r(0.14 + gz)])
        down = _kf(t.name, [f"lower the {d} into the {td} and release it", f"drop the {d} in the {td}"],
                   point="interior", offset=[-0.012, 0, _r(0.03 + gz)], gripper="open")
        up = 0.16
    elif t.kind == "drawer":
        above = _kf(t.name, [f"carry the {d} above the open {td}", f"move the {d} over the {td}"],
                    point="drawer_interior", offset=[-0.01, 0, _r(0.13 + gz)], orient="world")
        down = _kf(t.name, [f"lower the {d} into the {td} and release it", f"drop the {d} in the {td}"],
                   point="drawer_interior", offset=[-0.01, 0, _r(0.03 + gz)], orient="world", gripper="open",
                   reach_tolerance_m=0.08,
                   reach_why="the object touches down in the drawer before the grasp point reaches its target "
                             "(stopped 5-6.5 cm above, measured); the release drops it in")
        up = 0.1
    else:  # socket: the peg goes down into the hole
        above = _kf(t.name, [f"carry the {d} above the {td}", f"align the {d} over the {td}'s hole"], point="top",
                    offset=[0, 0, _r(0.06 + o.half_height + gz)])
        down = _kf(t.name, [f"insert the {d} into the {td} and release it", f"lower the {d} into the hole"],
                   point="interior", offset=[0, 0, _r(o.half_height + 0.006 + gz)], gripper="open", speed_mps=0.15,
                   reach_tolerance_m=0.04,
                   reach_why="the peg may touch the hole's floor before the grasp point reaches its target; "
                             "the release leaves it standing in the hole")
        up = 0.12
    kfs = [above, down, _kf("gripper", ["move the gripper up", f"retreat from the {td}"], offset=[0, 0, up])]
    return StepPlan(kfs, [(o.name, {"inside": {"object": o.name, "container": t.name}})],
                    [f"the {d} is inside the {td}, released"], o.name, roles={"carry": [0], "place": [1]},
                    order_matters=True)


class BesideParams(_Params):
    """carry-and-place beside a free object."""

    object: str
    target: str
    side: Literal["left", "right"] = "left"
    gap_m: float = Field(default=0.09, ge=0.07, le=0.14)
    carry_m: float = Field(default=0.12, ge=0.06, le=0.2)


def place_beside(p: BesideParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Carry the held object to one side of the target object and set it down on the table: 3 keyframes."""
    o = _need(bodies, "object", p.object, FREE_SHAPES)
    t = _need(bodies, "target", p.target, FREE_SHAPES)
    d, td = o.description, t.description
    dy = p.gap_m if p.side == "left" else -p.gap_m
    low = o.half_height - t.half_height + 0.006 + o.grasp_z
    kfs = [
        _kf(t.name, [f"carry the {d} to the {p.side} of the {td}", f"move the {d} next to the {td}"],
            offset=[0, _r(dy), _r(p.carry_m + low)], orient="world"),
        _kf(t.name, [f"set the {d} down beside the {td} and release it", f"put the {d} next to the {td}"],
            offset=[0, _r(dy), _r(low)], orient="world", gripper="open"),
        _kf("gripper", ["move the gripper up", "retreat upwards"], offset=[0, 0, 0.1]),
    ]
    success = {"all": [{"near": {"object": o.name, "target": t.name, "radius_m": _r(p.gap_m + 0.04)}},
                       {"not": {"near": {"object": o.name, "target": t.name, "radius_m": _r(p.gap_m - 0.04)}}},
                       {"on_table": {"object": o.name}}]}
    return StepPlan(kfs, [(o.name, success)],
                    [f"the {d} rests on the table {p.gap_m - 0.04:.2f}-{p.gap_m + 0.04:.2f} m from the {td}"],
                    o.name, roles={"carry": [0], "place": [1]}, order_matters=True)


# ----------------------------------------------------------------------------- push
class PushParams(_Params):
    """push / slide an object onto a target marker."""

    object: str
    target: str
    distance_m: tuple[float, float] = (0.13, 0.17)


def push(p: PushParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Close the gripper behind the object, lower it, push the object onto the marker, retreat: 4 keyframes.

    The marker is placed by this recipe: ``distance_m`` along the object's +y axis.
    """
    o = _need(bodies, "object", p.object, ("box", "cylinder"))
    t = _need(bodies, "target", p.target, ("marker",))
    d, td = o.description, t.description
    half = (o.size[1] if o.kind == "box" else 2 * o.size[0]) / 2
    kfs = [
        _kf(o.name, [f"move the closed gripper behind the {d}", "close the gripper and go behind the object"],
            offset=[0, _r(-(half + 0.0375)), 0.1], gripper="close"),
        _kf(o.name, [f"lower the gripper next to the {d}", "bring the gripper down beside the object"],
            offset=[0, _r(-(half + 0.0325)), 0.0]),
        _kf(t.name, [f"push the {d} onto the {td}", f"slide the {d} to the {td}"],
            offset=[0, _r(-(half + 0.0135)), 0.02], speed_mps=0.12),
        _kf("gripper", ["lift the gripper away", "retreat upwards"], offset=[0, 0, 0.1]),
    ]
    lo, hi = p.distance_m
    return StepPlan(kfs, [(o.name, {"near": {"object": o.name, "target": t.name, "radius_m": 0.03}})],
                    [f"the {d} lies within 3 cm of the {td}"], o.name, roles={"contact": [1, 2], "approach": [0]},
                    placements={t.name: {"relative_to": o.name, "x": [-0.01, 0.01], "y": [lo, hi], "yaw": 0.0}},
                    overrides={o.name: {"friction": 0.5}})


# ----------------------------------------------------------------------------- buttons
class PressParams(_Params):
    """press a button."""

    button: str


def press(p: PressParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Close the gripper above the button, press it, move up: 3 keyframes."""
    b = _need(bodies, "button", p.button, ("button",))
    d = b.description
    kfs = [
        _kf(b.name, [f"move the closed gripper above the {d}", f"go over the {d}"], point="top",
            offset=[0, 0, 0.08], gripper="close"),
        _kf(b.name, [f"press the {d}", f"push the {d} down"], point="top", offset=[0, 0, -0.004]),
        _kf("gripper", [f"move up from the {d}", f"lift the gripper off the {d}"], offset=[0, 0, 0.08]),
    ]
    return StepPlan(kfs, [(b.name, {"pressed": {"button": b.name}})], [f"the {d} was pressed"], b.name,
                    roles={"contact": [1], "approach": [0]})


# ----------------------------------------------------------------------------- drawer
class FixtureParams(_Params):
    """a fixture to act on."""

    fixture: str


def open_drawer(p: FixtureParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Grasp the handle from above, pull the drawer out and release, retreat: 4 keyframes."""
    f = _need(bodies, "fixture", p.fixture, ("drawer",))
    d = f.description
    kfs = [
        _kf(f.name, [f"move the gripper above the {d} handle", "bring the open gripper over the handle"],
            point="handle", offset=[0, 0, 0.1], gripper="open"),
        _kf(f.name, [f"grasp the {d} handle", "lower the gripper and close it on the handle"], point="handle",
            offset=[0, 0, 0.01], gripper="close"),
        _kf(f.name, [f"pull the {d} open and let go of the handle", "pull the handle towards the robot and release it"],
            point="handle", offset=[-0.14, 0, 0.01], gripper="open", reach_tolerance_m=0.03,
            reach_why="the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured)"),
        _kf("gripper", [f"move the gripper up and away from the {d}", "retreat upwards"], offset=[0, 0, 0.12]),
    ]
    return StepPlan(kfs, [(f.name, {"joint_above": {"fixture": f.name, "value": 0.1}})],
                    [f"the {d} is pulled out at least 10 cm"], f.name, roles={"grasp": [1], "contact": [2]},
                    joints={f.name: 0.0})


def close_drawer(p: FixtureParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Put the closed gripper in front of the handle and push the drawer shut: 4 keyframes."""
    f = _need(bodies, "fixture", p.fixture, ("drawer",))
    d = f.description
    start = f.joint if f.joint > 0 else 0.14  # as left by an open_drawer step (or the recipe's own start)
    kfs = [
        _kf(f.name, [f"close the gripper in front of the {d} handle", "move the closed gripper before the handle"],
            point="handle", offset=[-0.04, 0, 0.1], gripper="close"),
        _kf(f.name, ["lower the gripper to the handle", "bring the gripper down to handle height"], point="handle",
            offset=[-0.035, 0, 0.0]),
        _kf(f.name, [f"push the {d} closed", f"shove the {d} back in"], point="handle", offset=[_r(start - 0.015), 0, 0.0]),
        _kf("gripper", [f"move the gripper away from the {d}", "retreat upwards"], offset=[-0.03, 0, 0.1]),
    ]
    return StepPlan(kfs, [(f.name, {"joint_below": {"fixture": f.name, "value": 0.03}})],
                    [f"the {d} is pushed in to within 3 cm of closed"], f.name, roles={"contact": [1, 2]},
                    joints={f.name: 0.14})


# ----------------------------------------------------------------------------- lid
def open_lid(p: FixtureParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Grasp the lid's handle, swing the lid up in two moves, release, retreat: 5 keyframes."""
    f = _need(bodies, "fixture", p.fixture, ("lidbox",))
    d = f.description
    turned = [PI, 0, HALF_PI]
    kfs = [
        _kf(f.name, [f"move above the {d}'s lid handle", "go over the handle of the lid"], point="knob",
            offset=[0, 0, 0.1], orient="world", gripper="open"),
        _kf(f.name, ["grasp the lid's handle", "close the gripper on the lid's handle"], point="knob", rpy=turned,
            gripper="close"),
        _kf(f.name, ["start lifting the lid", "swing the lid up part of the way"], point="knob", angle=0.6, rpy=turned),
        _kf(f.name, ["swing the lid fully open and let go", "open the lid and release the handle"], point="knob",
            angle=1.05, rpy=turned, gripper="open"),
        _kf(f.name, ["move the gripper away from the lid", f"retreat from the {d}"], point="knob", angle=1.05,
            rpy=turned, offset=[0.07, 0, 0.04], reach_tolerance_m=0.05,
            reach_why="the point 7 cm beyond the raised handle lies at the edge of the arm's reach; IK settles "
                      "2-4.5 cm short (a nearer retreat drags the lid shut)"),
    ]
    return StepPlan(kfs, [(f.name, {"joint_above": {"fixture": f.name, "value": 0.8}})],
                    [f"the {d}'s lid is open beyond 0.8 rad"], f.name, roles={"grasp": [1], "contact": [2, 3]},
                    joints={f.name: 0.0})


class CloseLidParams(_Params):
    """close an open lid by pushing its back."""

    fixture: str
    angle: float = Field(default=1.2, ge=0.9, le=1.4)  # the lid's starting angle (rad)


def close_lid(p: CloseLidParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Go above and behind the open lid, touch its back, push it down in two moves, retreat: 6 keyframes."""
    f = _need(bodies, "fixture", p.fixture, ("lidbox",))
    d = f.description
    a = p.angle
    kfs = [
        _kf(f.name, ["close the gripper and move it over the back of the lid", "go above and behind the open lid"],
            point="lid_arc", angle=a, normal=0.08, offset=[0, 0, 0.1], gripper="close"),
        _kf(f.name, ["lower the gripper behind the lid", "descend behind the lid"], point="lid_arc", angle=a,
            normal=0.08),
        _kf(f.name, ["touch the back of the lid", "bring the gripper against the lid"], point="lid_arc", angle=a,
            normal=0.01),
        _kf(f.name, ["push the lid down part of the way", "start closing the lid"], point="lid_arc", angle=0.7,
            normal=0.005),
        _kf(f.name, ["push the lid shut", f"close the {d}'s lid"], point="lid_arc", angle=0.25, normal=0.015),
        _kf("gripper", ["move the gripper up", f"retreat from the {d}"], offset=[0, 0, 0.1]),
    ]
    return StepPlan(kfs, [(f.name, {"joint_below": {"fixture": f.name, "value": 0.15}})],
                    [f"the {d}'s lid is shut (below 0.15 rad)"], f.name, roles={"contact": [2, 3, 4]},
                    joints={f.name: a})


# ----------------------------------------------------------------------------- door
class DoorParams(_Params):
    """open a hinged door by its handle (to ``angle``), or push an open one shut."""

    fixture: str
    angle: float = Field(default=1.05, ge=0.6, le=1.4)  # open: how far to swing it; close: its starting angle


def open_door(p: DoorParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Grasp the door's handle from above, swing the door open along the handle's arc, release, retreat: 6 keyframes.

    The hand turns with the door (yaw -angle), so the fingers open across the handle and do not push it back.
    """
    f = _need(bodies, "fixture", p.fixture, ("door",))
    d = f.description
    a = p.angle
    why = ("the hand pulls the handle along chords of its arc while the door's hinge holds it on the arc; "
           "the hand ends up to 3 cm off the chord's end (measured)")
    kfs = [
        _kf(f.name, [f"move the gripper above the {d}'s handle", "bring the open gripper over the door handle"],
            point="door_handle", offset=[0, 0, 0.1], gripper="open"),
        _kf(f.name, [f"grasp the {d}'s handle", "lower the gripper and close it on the handle"], point="door_handle",
            offset=[0, 0, 0.01], gripper="close"),
        _kf(f.name, [f"start pulling the {d} open", "swing the door towards the robot"], point="door_handle",
            angle=_r(a / 3), offset=[0, 0, 0.01], rpy=[PI, 0, _r(-a / 3)], reach_tolerance_m=0.03, reach_why=why),
        _kf(f.name, [f"keep swinging the {d} open", "pull the door further open"], point="door_handle",
            angle=_r(2 * a / 3), offset=[0, 0, 0.01], rpy=[PI, 0, _r(-2 * a / 3)], reach_tolerance_m=0.03, reach_why=why),
        _kf(f.name, [f"swing the {d} fully open and let go", "open the door and release the handle"],
            point="door_handle", angle=_r(a), offset=[0, 0, 0.01], rpy=[PI, 0, _r(-a)], gripper="open",
            reach_tolerance_m=0.03, reach_why=why),
        _kf("gripper", [f"move the gripper up and away from the {d}", "retreat upwards"], offset=[0, 0, 0.1]),
    ]
    target = _r(a - 0.3)
    return StepPlan(kfs, [(f.name, {"joint_above": {"fixture": f.name, "value": target}})],
                    [f"the {d} is open beyond {target:g} rad"], f.name,
                    roles={"grasp": [1], "carry": [2, 3], "contact": [2, 3, 4]},
                    joints={f.name: 0.0})


def close_door(p: DoorParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Put the closed gripper in front of the open door, push its face round to shut, retreat: 6 keyframes.

    The hand's long side stays parallel to the door (yaw -angle), so only the fingers meet it.
    """
    f = _need(bodies, "fixture", p.fixture, ("door",))
    d = f.description
    a = f.joint if f.joint > 0 else p.angle  # as left by an open_door step (or the recipe's own start)
    z = -0.035  # below the door's mid-height: the hand clears the crate's walls
    turn = [PI, 0, _r(-a)]
    kfs = [
        _kf(f.name, [f"close the gripper and move it in front of the open {d}", "go over the front of the open door"],
            point="door_arc", angle=_r(a), normal=0.07, offset=[0, 0, 0.1], rpy=turn, gripper="close"),
        _kf(f.name, [f"lower the gripper in front of the {d}", "descend next to the door's face"], point="door_arc",
            angle=_r(a), normal=0.07, offset=[0, 0, z], rpy=turn),
        _kf(f.name, [f"touch the front of the {d}", "bring the gripper against the door"], point="door_arc",
            angle=_r(a), normal=0.012, offset=[0, 0, z], rpy=turn),
        _kf(f.name, [f"push the {d} part of the way shut", "start closing the door"], point="door_arc",
            angle=_r(a / 2), normal=0.008, offset=[0, 0, z], rpy=[PI, 0, _r(-a / 2)], reach_tolerance_m=0.03,
            reach_tolerance_deg=10,
            reach_why="the pushed door swings on ahead of the fingers, which then move on without touching it; "
                      "the hand's housing stays against the door, which turns it up to 6 degrees from its target "
                      "orientation (measured)"),
        _kf(f.name, [f"push the {d} shut", f"close the {d}"], point="door_arc", angle=0.0, normal=0.008,
            offset=[0, 0, z], reach_tolerance_m=0.12, reach_tolerance_deg=40,
            reach_why="the hand's housing meets the shut door's top edge while the fingers are still 7-11 cm "
                      "short of their target just off the door's face (measured); the door is shut by then, and "
                      "pressed against that edge the hand ends 23-34 degrees from its target orientation (measured)"),
        _kf("gripper", ["move the gripper up", f"retreat from the {d}"], offset=[-0.03, 0, 0.1]),
    ]
    return StepPlan(kfs, [(f.name, {"joint_below": {"fixture": f.name, "value": 0.15}})],
                    [f"the {d} is shut (below 0.15 rad)"], f.name, roles={"contact": [2, 3, 4]},
                    joints={f.name: _r(a)})


# ----------------------------------------------------------------------------- knob
class KnobParams(_Params):
    """turn a knob (dial) by ``turn_rad`` (counter-clockwise seen from above when positive)."""

    fixture: str
    turn_rad: float = Field(default=1.2, ge=-2.0, le=2.0)


def turn_knob(p: KnobParams, bodies: dict[str, BodyInfo]) -> StepPlan:
    """Grasp the knob's grip bar from above, turn the hand in two moves, release, retreat: 5 keyframes."""
    f = _need(bodies, "fixture", p.fixture, ("knob",))
    if abs(p.turn_rad) < 0.5:
        raise RecipeError("turn_rad", "expected a turn of at least 0.5 rad either way")
    d = f.description
    q0, q1 = f.joint, f.joint + p.turn_rad
    way = "counter-clockwise" if p.turn_rad > 0 else "clockwise"
    kfs = [
        _kf(f.name, [f"move the gripper above the {d}", f"hover over the {d}"], point="top", offset=[0, 0, 0.08],
            rpy=[PI, 0, _r(q0)], gripper="open"),
        _kf(f.name, [f"grasp the {d}", f"close the gripper on the {d}'s grip"], point="grip", rpy=[PI, 0, _r(q0)],
            gripper="close"),
        _kf(f.name, [f"start turning the {d} {way}", f"turn the {d} part of the way"], point="grip",
            rpy=[PI, 0, _r((q0 + q1) / 2)]),
        _kf(f.name, [f"turn the {d} {way} to the mark and let go", f"finish turning the {d} and release it"],
            point="grip", rpy=[PI, 0, _r(q1)], gripper="open"),
        _kf(f.name, ["move the gripper up", f"retreat from the {d}"], point="top", offset=[0, 0, 0.08],
            rpy=[PI, 0, _r(q1)]),
    ]
    past = _r(q0 + p.turn_rad * 0.7)
    pred = {"joint_above" if p.turn_rad > 0 else "joint_below": {"fixture": f.name, "value": past}}
    words = f"the {d} is turned {way} past {past:g} rad"
    return StepPlan(kfs, [(f.name, pred)], [words], f.name, roles={"grasp": [1], "carry": [2], "contact": [2, 3]},
                    joints={f.name: f.joint})


RECIPES: dict[str, tuple[type[_Params], Any]] = {
    "pick": (PickParams, pick),
    "place_on": (PlaceParams, place_on),
    "place_in": (PlaceParams, place_in),
    "place_beside": (BesideParams, place_beside),
    "push": (PushParams, push),
    "press": (PressParams, press),
    "open_drawer": (FixtureParams, open_drawer),
    "close_drawer": (FixtureParams, close_drawer),
    "open_lid": (FixtureParams, open_lid),
    "close_lid": (CloseLidParams, close_lid),
    "open_door": (DoorParams, open_door),
    "close_door": (DoorParams, close_door),
    "turn_knob": (KnobParams, turn_knob),
}
# Macro recipes expand into primitive steps (the composer expands them first).
MACROS = ("pick_place_on", "pick_place_in", "pick_place_beside", "insert_peg", "stack")

__all__ = ["MACROS", "RECIPES", "BodyInfo", "RecipeError", "StepPlan"]
