"""The declarative task format (YAML) and its validated loader.

A task file holds a scene (free objects and fixtures with placement ranges randomised by seed),
ordered keyframes (a gripper pose relative to an anchor plus a gripper action on arrival, and
1-3 paraphrases of the sub-task), and a success predicate composed from registered predicates.
Loading errors name the file, the key path and what was expected.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from failgen_core.errors import FailAtlasError

PI = math.pi

# Named points a keyframe may use, per anchor kind (resolved in failgen_core.episode).
OBJECT_POINTS = ("center", "top", "bottom")
FIXTURE_POINTS: dict[str, tuple[str, ...]] = {
    "drawer": ("handle", "drawer_interior", "drawer_front"),
    "lidbox": ("lid_arc", "knob", "interior"),
    "button": ("top", "center"),
    "plate": ("top", "center"),
    "tray": ("interior", "center"),
    "marker": ("center",),
    "shelf": ("top", "center"),
    "socket": ("interior", "top", "center"),
    "door": ("door_handle", "door_arc", "center"),
    "knob": ("grip", "top", "center"),
}
# Colour names understood by failgen_core.sim.assets.rgba (kept here so loading needs no pybullet).
COLOR_NAMES = ("red", "green", "blue", "yellow", "orange", "purple", "pink", "cyan", "white", "grey", "brown",
               "black", "wood")


def _check_color(v: str | list[float]) -> str | list[float]:
    if isinstance(v, str):
        if v not in COLOR_NAMES:
            raise ValueError(f"unknown colour {v!r}; expected one of {', '.join(COLOR_NAMES)} or 3/4 numbers")
    elif len(v) not in (3, 4) or any(not 0.0 <= c <= 1.0 for c in v):
        raise ValueError("expected a colour name or 3/4 numbers within 0..1")
    return v


class TaskFileError(FailAtlasError, ValueError):
    """A task (or failure) file that cannot be loaded; the message names file and key."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Range(_Strict):
    """A closed interval sampled uniformly (a single number means a fixed value)."""

    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self) -> Range:
        if self.high < self.low:
            raise ValueError(f"range high {self.high} is below low {self.low}")
        return self


def _to_range(value: Any) -> Any:
    if isinstance(value, int | float):
        return {"low": float(value), "high": float(value)}
    if isinstance(value, list | tuple) and len(value) == 2:
        return {"low": value[0], "high": value[1]}
    return value


class Placement(_Strict):
    """Where a body is put at episode start: ranges in the world frame or relative to a body."""

    x: Range = Field(default_factory=lambda: Range(low=0.5, high=0.5))
    y: Range = Field(default_factory=lambda: Range(low=0.0, high=0.0))
    yaw: Range = Field(default_factory=lambda: Range(low=0.0, high=0.0))
    relative_to: str | None = None  # x/y/yaw are then offsets in that body's yaw frame

    @field_validator("x", "y", "yaw", mode="before")
    @classmethod
    def _ranges(cls, v: Any) -> Any:
        return _to_range(v)


class ObjectSpec(_Strict):
    """A free object: a primitive (box, cylinder, sphere) or a mesh generated at run time (mug, ring, L)."""

    name: str
    shape: Literal["box", "cylinder", "sphere", "mug", "ring", "lshape"]
    # box: x y z; cylinder: radius height; sphere: radius; generated meshes (failgen_core.sim.shapes):
    # mug: radius height; ring: ring radius, tube radius; lshape: long arm, short arm, width, height (m)
    size: list[float]
    color: str | list[float]
    description: str  # words used in questions and answers ("red block")
    mass: float = 0.1
    friction: float = 1.0
    distractor: bool = False  # a look-alike that the task must not use
    place: Placement = Field(default_factory=Placement)
    on: str | None = None  # start resting on top of this body instead of the table

    @field_validator("color")
    @classmethod
    def _color(cls, v: str | list[float]) -> str | list[float]:
        return _check_color(v)

    @model_validator(mode="after")
    def _size(self) -> ObjectSpec:
        need = {"box": 3, "cylinder": 2, "sphere": 1, "mug": 2, "ring": 2, "lshape": 4}[self.shape]
        if len(self.size) != need:
            raise ValueError(f"a {self.shape} needs {need} size values, got {len(self.size)}")
        if any(s <= 0 for s in self.size):
            raise ValueError("sizes must be positive")
        return self


class FixtureSpec(_Strict):
    """A fixed-base fixture generated as URDF (articulated or static)."""

    name: str
    kind: Literal["drawer", "lidbox", "button", "tray", "plate", "marker", "shelf", "socket", "door", "knob"]
    color: str | list[float] = "grey"
    description: str
    place: Placement = Field(default_factory=Placement)
    joint: float = 0.0  # initial joint position (drawer travel m; lid, door, knob angle rad)

    @field_validator("color")
    @classmethod
    def _color(cls, v: str | list[float]) -> str | list[float]:
        return _check_color(v)


class KeyframeSpec(_Strict):
    """A target gripper pose relative to an anchor, and the gripper action on arrival."""

    anchor: str = "world"  # body name, "world" or "gripper" (the pose at keyframe start)
    point: str = "center"  # a named point of the anchor (fixtures: handle, interior, top, lid_arc, ...)
    angle: float = 0.0  # lid / door angle of the lid_arc, knob, door_handle and door_arc points (rad)
    normal: float = 0.0  # lid_arc: distance out of the lid's top face along its normal (m)
    offset: list[float] = Field(default_factory=lambda: [0.0, 0.0, 0.0])  # anchor yaw frame (m)
    rpy: list[float] = Field(default_factory=lambda: [PI, 0.0, 0.0])  # relative to the anchor yaw
    orient: Literal["anchor", "world"] = "anchor"  # whether rpy's yaw follows the anchor's yaw
    gripper: Literal["open", "close", "none"] = "none"
    speed_mps: float | None = Field(default=None, gt=0, le=1.5)  # end-effector speed of this move
    # The measured outcome's reach tolerance for this keyframe (default 2 cm), with the reason a
    # nominal demonstration cannot end nearer its target (e.g. a body the hand carries stops it).
    reach_tolerance_m: float | None = Field(default=None, gt=0, le=0.2)
    # How far (degrees) a nominal demonstration may end from this keyframe's target orientation
    # (default 5); it too needs reach_why.
    reach_tolerance_deg: float | None = Field(default=None, gt=0, le=180)
    reach_why: str | None = None
    subtask: list[str]  # 1-3 paraphrases of "move to this keyframe and do its action"

    @field_validator("offset", "rpy")
    @classmethod
    def _three(cls, v: list[float]) -> list[float]:
        if len(v) != 3:
            raise ValueError(f"expected 3 numbers, got {len(v)}")
        return v

    @model_validator(mode="after")
    def _reach_reason(self) -> KeyframeSpec:
        for name in ("reach_tolerance_m", "reach_tolerance_deg"):
            if getattr(self, name) is not None and not (self.reach_why or "").strip():
                raise ValueError(f"{name} needs reach_why: say why the demonstration cannot end nearer")
        return self

    @field_validator("subtask")
    @classmethod
    def _paraphrases(cls, v: list[str]) -> list[str]:
        if not 1 <= len(v) <= 3:
            raise ValueError(f"expected 1-3 paraphrases, got {len(v)}")
        if any(not s.strip() for s in v):
            raise ValueError("paraphrases must not be empty")
        return v


class TaskSpec(_Strict):
    """A whole task recipe."""

    name: str
    family: str
    description: str
    randomisation: str  # what the seed changes, in words (documentation)
    success_condition: str  # the success predicate, in words (documentation)
    objects: list[ObjectSpec] = Field(default_factory=list)
    fixtures: list[FixtureSpec] = Field(default_factory=list)
    keyframes: list[KeyframeSpec]
    success: dict[str, Any]
    min_separation_m: float = 0.12  # between sampled table positions (a finger must fit between)
    order_matters: bool = False  # whether swapping two sub-tasks changes the outcome
    heldout: bool = False  # in the default held-out set (its family or objects are not in training)

    @model_validator(mode="after")
    def _references(self) -> TaskSpec:
        names = [o.name for o in self.objects] + [f.name for f in self.fixtures]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"duplicate body names: {sorted(dup)}")
        if not self.keyframes:
            raise ValueError("a task needs at least one keyframe")
        kinds = {o.name: "object" for o in self.objects} | {f.name: f.kind for f in self.fixtures}
        for i, kf in enumerate(self.keyframes):
            if kf.anchor not in kinds and kf.anchor not in ("world", "gripper"):
                raise ValueError(f"keyframes[{i}].anchor: unknown body {kf.anchor!r}")
            if kf.anchor in kinds:
                allowed = OBJECT_POINTS if kinds[kf.anchor] == "object" else FIXTURE_POINTS[kinds[kf.anchor]]
                if kf.point not in allowed:
                    raise ValueError(f"keyframes[{i}].point: {kf.anchor!r} has no point {kf.point!r}; "
                                     f"expected one of {', '.join(allowed)}")
        depends: dict[str, str] = {}
        for group, bodies in (("objects", self.objects), ("fixtures", self.fixtures)):
            for j, body in enumerate(bodies):
                refs = [("place.relative_to", body.place.relative_to), ("on", getattr(body, "on", None))]
                for key, ref in refs:
                    if ref is None:
                        continue
                    if ref not in kinds or ref == body.name:
                        raise ValueError(f"{group}[{j}].{key}: expected another body of the task, got {ref!r}")
                    depends[body.name] = ref
        for name in depends:  # placement references must not form a cycle
            seen, cur = {name}, name
            while cur in depends:
                cur = depends[cur]
                if cur in seen:
                    raise ValueError(f"placement of {name!r}: relative_to / on references form a cycle")
                seen.add(cur)
        return self

    @property
    def body_names(self) -> list[str]:
        """All object and fixture names."""
        return [o.name for o in self.objects] + [f.name for f in self.fixtures]

    def description_of(self, name: str) -> str:
        """Words for a body name."""
        for body in [*self.objects, *self.fixtures]:
            if body.name == name:
                return body.description
        return name.replace("_", " ")


def _key_path(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<root>"


def load_yaml_file(path: Path) -> Any:
    """Parse a YAML file; syntax errors name the file and line."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise TaskFileError(f"{path}: cannot read: {exc}") from exc
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise TaskFileError(f"{path}: invalid YAML{where}: {problem}") from None


def format_validation_error(path: Path, exc: ValidationError) -> str:
    """One line per problem: ``file: key.path: message``."""
    lines = []
    for err in exc.errors():
        msg = str(err["msg"]).removeprefix("Value error, ")
        loc = tuple(err["loc"])
        # Model-level checks already start their message with the key path.
        lines.append(f"{path}: {_key_path(loc)}: {msg}" if loc else f"{path}: {msg}")
    return "\n".join(lines)


def load_task(path: str | Path) -> TaskSpec:
    """Load and validate a task file (including its success predicate).

    Raises:
        TaskFileError: naming the file, the key path and what was expected.
    """
    from failgen_core.tasks.predicates import validate_predicate

    path = Path(path)
    data = load_yaml_file(path)
    if not isinstance(data, dict):
        raise TaskFileError(f"{path}: <root>: expected a mapping of task fields, got {type(data).__name__}")
    try:
        task = TaskSpec.model_validate(data)
    except ValidationError as exc:
        raise TaskFileError(format_validation_error(path, exc)) from None
    kinds = {o.name: o.shape for o in task.objects} | {f.name: f.kind for f in task.fixtures}
    try:
        validate_predicate(task.success, kinds, key="success")
    except ValueError as exc:
        raise TaskFileError(f"{path}: {exc}") from None
    if task.name != path.stem:
        raise TaskFileError(f"{path}: name: expected the file stem {path.stem!r}, got {task.name!r}")
    return task


def task_hash(path: str | Path) -> str:
    """sha256 of a task file's bytes (recorded when copied into a dataset)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
