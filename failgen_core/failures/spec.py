"""The failure-type specs: one record per type, everything about it that needs no simulator.

A :class:`FailureTypeSpec` says what a type is called, its AHA failure mode, the config fields it
reads (with their defaults), where it applies (which keyframes, pairs or objects), the phrases that
name it in an answer (one table for ``failatlas check``, the importers and ``failatlas eval``), the
placeholders its answer templates may use and how they are filled, and how a viewer labels the
perturbed keyframe. The simulator side (the injection, the sampler and the measured outcome) lives
in :mod:`failgen_core.failures.types` and attaches to a spec by its name.

Everything else derives from :data:`REGISTRY`: the vocabulary lists and the mode map
(:mod:`failgen_core.dataset.vocabulary`), the failure-config schema (:mod:`failgen_core.failures.config`),
the template keys and placeholders (:mod:`failgen_core.qa.templates`), answer parsing
(:mod:`evaluation.parsing`) and the physics rules that need the held body. A new type is one more
:func:`register_spec` call (and its injection class, :func:`failgen_core.failures.types.register`):
no table elsewhere lists the types. Those derived tables are read through :class:`RegistryView` and
:class:`RegistryNames`, which recompute when the registry changes, so a type registered after import
(a plug-in module, a test) is validated, generated, checked and parsed like the packaged ones.

This module imports only the standard library, so the store, the curation checks and the
evaluation read it without loading the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, Literal, Protocol, TypeVar, overload

__all__ = [
    "AXES",
    "REGISTRY",
    "FailureTypeSpec",
    "RangeParam",
    "RegistryNames",
    "RegistryView",
    "TemplateTools",
    "format_angle",
    "format_distance",
    "register_spec",
    "registry_version",
    "spec_of",
    "unregister_spec",
]

AXES: tuple[str, ...] = ("x", "y", "z")

Site = Literal["keyframes", "pairs", "alternatives"]
# Where a keyframe-site type applies, read by the full default config and by the task composer:
# "close" keyframes that close the gripper (composer: the recipes' grasp role), "held" keyframes
# whose motion carries what the gripper closed on (composer: carry after a grasp), "reach" and
# "turn" every keyframe (composer: grasp, place and contact keyframes), "after_first" every
# keyframe but the first (composer: the turn keyframes after the first).
Where = Literal["close", "held", "reach", "turn", "after_first"]


@dataclass(frozen=True)
class RangeParam:
    """A ``[low, high]`` config field a type samples from, with its default."""

    name: str  # FailureEntry field
    default: tuple[float, float] | tuple[int, int]
    integer: bool = False  # the range holds whole numbers (sim steps)
    unit: str = ""  # what the numbers count ("steps", "m", "rad")


class TemplateTools(Protocol):
    """What a spec's placeholder filler may ask of the answer context (see ``qa.templates``)."""

    def param(self, key: str) -> Any:
        """The sampled parameter ``key`` (raises ``ValueError`` naming it when absent)."""

    def subtask(self, index: Any, what: str) -> str:
        """The text of sub-task ``index`` as a clause (``what`` names the value in errors)."""

    def describe(self, name: str) -> str:
        """Words for an object name (its description, else the name with spaces)."""


Filler = Callable[["FailureTypeSpec", TemplateTools], dict[str, str]]


def _no_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    return {}


@dataclass(frozen=True)
class FailureTypeSpec:
    """Everything about one failure type that needs no simulator."""

    name: str  # failure_type as stored and written in configs
    mode: str  # AHA failure mode
    summary: str  # what the injection does, in one sentence
    patterns: tuple[str, ...]  # regexes (lower-cased text) that clearly name this type in an answer
    priority: int  # when an answer names several types, eval reads the one with the lowest priority
    site: Site = "keyframes"  # how a config entry lists injection sites
    where: Where | None = None  # where a keyframe-site type applies (see ``Where``)
    ranges: tuple[RangeParam, ...] = ()  # sampled ranges the config may set
    placeholders: tuple[str, ...] = ()  # template placeholders beyond the ones every failure has
    fill: Filler = _no_values  # values of ``placeholders``
    # Words for each of ``placeholders`` when the parameters are not known (a classifier's answer).
    neutral: Mapping[str, str] = field(default_factory=dict)
    object_from_params: bool = False  # "{object}" is the sampled ``params["object"]`` when there is one
    axis: str | None = None  # the world axis of an axis type
    # The ``failatlas check`` physics rule that re-checks this type's validity from the held body.
    held_body_rule: str | None = None
    label: Callable[[int, Mapping[str, Any]], str] = field(default=lambda k, params: "")  # keyframe label detail
    synthetic_phrase: str = "the sub-task failed near the {o}"  # benchmark data: {o} object, {n} a number
    # The type's own answer templates ({"terse": ..., "descriptive": ...}), used by every template set
    # that does not list the type; empty: each template file must list it.
    templates: Mapping[str, str] = field(default_factory=dict)

    @property
    def config_fields(self) -> tuple[str, ...]:
        """The FailureEntry fields this type reads."""
        sites = {"keyframes": ("keyframes",), "pairs": ("pairs",), "alternatives": ("keyframes", "original",
                                                                                     "alternatives")}[self.site]
        return (*sites, *(r.name for r in self.ranges))


REGISTRY: dict[str, FailureTypeSpec] = {}
_VERSION = [0]  # bumped by every change of REGISTRY; the derived views recompute when it moves


def registry_version() -> int:
    """A number that changes whenever a type is registered or removed (a cache key for derived tables)."""
    return _VERSION[0]


def register_spec(spec: FailureTypeSpec) -> FailureTypeSpec:
    """Add a failure type to the registry (a later spec of the same name replaces it).

    Raises:
        ValueError: a range field is declared with another default by an earlier type, or the spec's
            ``templates`` are given without both variants.
    """
    for r in spec.ranges:
        for other in REGISTRY.values():
            for o in other.ranges:
                if o.name == r.name and o != r and other.name != spec.name:
                    raise ValueError(f"failure type {spec.name}: range {r.name} differs from {other.name}'s ({o} vs {r})")
    if spec.templates and set(spec.templates) != {"terse", "descriptive"}:
        raise ValueError(f"failure type {spec.name}: templates must give 'terse' and 'descriptive', "
                         f"got {', '.join(sorted(spec.templates))}")
    REGISTRY[spec.name] = spec
    _VERSION[0] += 1
    return spec


def unregister_spec(name: str) -> FailureTypeSpec:
    """Remove a registered failure type (a plug-in's or a test's); returns its spec.

    Raises:
        ValueError: the type is not registered.
    """
    spec = spec_of(name)
    del REGISTRY[name]
    _VERSION[0] += 1
    return spec


def spec_of(failure_type: str) -> FailureTypeSpec:
    """The spec of a registered failure type.

    Raises:
        ValueError: the type is not registered (the message lists the known ones).
    """
    if failure_type not in REGISTRY:
        raise ValueError(f"unknown failure type {failure_type!r}; known: {', '.join(REGISTRY)}")
    return REGISTRY[failure_type]


# --------------------------------------------------------------------------------------------
# Tables derived from the registry, recomputed when it changes

V = TypeVar("V")


class RegistryView(Mapping[str, V], Generic[V]):
    """A read-only mapping computed from :data:`REGISTRY` by ``build``, recomputed after every change.

    Module-level tables (the mode map, the phrase table, the placeholder names) are views, so code
    that imported them once still sees a type registered later.
    """

    def __init__(self, build: Callable[[], Mapping[str, V]]) -> None:
        self._build = build
        self._version = -1
        self._data: Mapping[str, V] = {}

    def _current(self) -> Mapping[str, V]:
        if self._version != _VERSION[0]:
            self._data, self._version = dict(self._build()), _VERSION[0]
        return self._data

    def __getitem__(self, key: str) -> V:
        return self._current()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._current())

    def __len__(self) -> int:
        return len(self._current())

    def __contains__(self, key: object) -> bool:
        return key in self._current()

    def __repr__(self) -> str:
        return repr(dict(self._current()))

    def __reduce__(self) -> tuple[Any, ...]:
        return dict, (dict(self._current()),)  # pickled (to a worker) as the table it is now


class RegistryNames(Sequence[str]):
    """A read-only tuple of names computed from :data:`REGISTRY` by ``build``, recomputed after every change.

    It compares, hashes, adds and pickles as the tuple it currently is.
    """

    def __init__(self, build: Callable[[], Sequence[str]]) -> None:
        self._build = build
        self._version = -1
        self._names: tuple[str, ...] = ()
        self._set: frozenset[str] = frozenset()

    def _current(self) -> tuple[str, ...]:
        if self._version != _VERSION[0]:
            self._names = tuple(self._build())
            self._set, self._version = frozenset(self._names), _VERSION[0]
        return self._names

    @overload
    def __getitem__(self, index: int) -> str: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[str, ...]: ...

    def __getitem__(self, index: int | slice) -> str | tuple[str, ...]:
        return self._current()[index]

    def __len__(self) -> int:
        return len(self._current())

    def __iter__(self) -> Iterator[str]:
        return iter(self._current())

    def __contains__(self, name: object) -> bool:
        self._current()
        return name in self._set

    def __eq__(self, other: object) -> bool:
        if isinstance(other, RegistryNames):
            return self._current() == other._current()
        return self._current() == other if isinstance(other, tuple) else NotImplemented

    def __hash__(self) -> int:
        return hash(self._current())

    def __add__(self, other: Sequence[str]) -> tuple[str, ...]:
        return self._current() + tuple(other)

    def __radd__(self, other: Sequence[str]) -> tuple[str, ...]:
        return tuple(other) + self._current()

    def __repr__(self) -> str:
        return repr(self._current())

    def __reduce__(self) -> tuple[Any, ...]:
        return tuple, (self._current(),)


# --------------------------------------------------------------------------------------------
# Text helpers of the answer values

# World frame: the robot base at the origin facing +x, so +y is the robot's left and +z is up.
_DIRECTIONS: Mapping[tuple[str, bool], str] = {
    ("x", True): "forward (away from the robot)",
    ("x", False): "backward (toward the robot)",
    ("y", True): "to the left",
    ("y", False): "to the right",
    ("z", True): "up",
    ("z", False): "down",
}
_ANGLE_NAMES: Mapping[str, str] = {"x": "roll", "y": "pitch", "z": "yaw"}


def format_distance(delta_m: float) -> str:
    """Human text for a distance: "7 mm", "4.5 cm", "35 cm", "1.2 m" (sign ignored).

    Args:
        delta_m: Distance in metres.

    Returns:
        The magnitude rounded to a readable unit.
    """
    mm = round(abs(delta_m) * 1000)
    if mm < 1:
        return "less than 1 mm"
    if mm < 10:
        return f"{mm} mm"
    if mm < 100:
        return f"{mm / 10:.1f}".removesuffix(".0") + " cm"
    cm = round(mm / 10)
    if cm < 100:
        return f"{cm} cm"
    return f"{mm / 1000:.2f}".rstrip("0").rstrip(".") + " m"


def format_angle(delta_rad: float) -> str:
    """Human text for an angle in whole degrees: "35 degrees", "1 degree" (sign ignored).

    Args:
        delta_rad: Angle in radians.

    Returns:
        The magnitude in degrees.
    """
    degrees = round(abs(math.degrees(delta_rad)))
    if degrees < 1:
        return "less than 1 degree"
    return "1 degree" if degrees == 1 else f"{degrees} degrees"


def _axis_of(spec: FailureTypeSpec, tools: TemplateTools) -> str:
    # The type fixes the axis; params may repeat it, and a disagreement is a generator bug.
    assert spec.axis is not None
    try:
        given = tools.param("axis")
    except ValueError:
        given = spec.axis
    if given != spec.axis:
        raise ValueError(f"{spec.name}: params axis {given!r} contradicts the failure type")
    return spec.axis


# --------------------------------------------------------------------------------------------
# The registered types. Patterns: AHA's own failure sentences ("The robot gripper fails to close
# the gripper", "There is no rotation for the robot gripper", "not the right action sequence"),
# our templates (failgen_core/qa/*.yaml) and common paraphrases. Tests check every packaged
# template and every AHA sentence names its own type and no other.


def _steps_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    try:  # the release step it really fired at, when recorded; the sampled earliest step otherwise
        steps = int(tools.param("steps_into_keyframe"))
    except ValueError:
        steps = int(tools.param("fail_after"))
    return {"fail_after": str(steps), "fail_after_steps": "1 step" if steps == 1 else f"{steps} steps"}


register_spec(FailureTypeSpec(
    name="grasp", mode="no_grasp", priority=10, where="close",
    summary="drops the close command of keyframe k",
    patterns=(
        r"never (?:closed|closes|grasped|grasps|gripped)", r"(?:did not|didn't|does not|doesn't) (?:close|grasp|grip)\b",
        r"without (?:closing|grasping|gripping)", r"\bno grasp\b", r"missed the grasp", r"came away empty",
        r"empty[- ]handed", r"(?:stayed|remained) open", r"fail(?:s|ed)? to (?:close|grasp|grip)\b",
    ),
    object_from_params=True,
    label=lambda k, params: "gripper never closes",
    synthetic_phrase="the gripper reached the {o} but never closed on it",
))
register_spec(FailureTypeSpec(
    name="slip", mode="slip", priority=9, where="held",
    summary="releases the held object once it is off its support, fail_after steps or later into keyframe k",
    patterns=(
        r"\bslip", r"slid (?:out|from|off)", r"\bdropped\b", r"\bfell\b", r"lost (?:its |the )?(?:grip|hold)",
        r"\blet go\b", r"released .{0,40}too (?:early|soon)", r"fail(?:s|ed)? to hold\b",
    ),
    ranges=(RangeParam("fail_after", (5, 30), integer=True, unit="steps"),),
    placeholders=("fail_after", "fail_after_steps"), fill=_steps_values, object_from_params=True,
    neutral={"fail_after": "a few", "fail_after_steps": "a few steps"},
    held_body_rule="physics_slip_nothing_held",
    label=lambda k, params: f"after {int(params['fail_after'])} steps" if "fail_after" in params else "",
    synthetic_phrase="the {o} slipped out of the gripper after {n} steps",
))

_TRANSLATION_PATTERNS: Mapping[str, tuple[str, ...]] = {
    "x": (r"\b(?:mm|cm|m) (?:forward|backward)s?\b", r"too far (?:forward|backward|back)s?\b",
          r"forward \(away", r"backward \(toward"),
    "y": (r"\b(?:mm|cm|m) to the (?:left|right)\b", r"too far (?:to the )?(?:left|right|sideways)\b",
          r"to the (?:left|right) of where", r"(?:left|right) of where it should"),
    "z": (r"too far (?:up|down)\b", r"too (?:high|low)\b", r"wrong height",
          r"(?:moved|shifted) (?:\d+(?:\.\d+)? (?:mm|cm|m)|less than 1 mm) (?:up|down)\b"),
}
_ROTATION_PATTERNS: Mapping[str, tuple[str, ...]] = {
    "x": (r"\broll\b(?! (?:off|away|over|out))", r"\brolled (?:by )?(?:\d|less than)"),
    "y": (r"\bpitch(?:ed)?\b",),
    "z": (r"\byaw(?:ed)?\b", r"(?:about|around) (?:the )?vertical axis"),
}
_SYNTHETIC_TRANSLATION = {"x": "the gripper was offset by {n} mm along x and missed the {o}",
                          "y": "the gripper was offset by {n} mm along y and missed the {o}",
                          "z": "the gripper stopped {n} mm too high above the {o}"}
_SYNTHETIC_ROTATION = {"x": "the gripper was rolled by {n} degrees and could not hold the {o}",
                       "y": "the gripper was pitched by {n} degrees and could not hold the {o}",
                       "z": "the gripper was yawed by {n} degrees and knocked the {o}"}


def _translation_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    axis = _axis_of(spec, tools)
    delta = float(tools.param("delta_m"))
    return {"axis": axis, "distance": format_distance(delta), "direction": _DIRECTIONS[axis, delta >= 0]}


def _rotation_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    axis = _axis_of(spec, tools)
    delta = float(tools.param("delta_rad"))
    return {"axis": axis, "angle_name": _ANGLE_NAMES[axis], "angle": format_angle(delta),
            "rotation_direction": "counter-clockwise" if delta >= 0 else "clockwise"}


def _translation_label(k: int, params: Mapping[str, Any]) -> str:
    return f"{float(params['delta_m']) * 100:+.1f} cm" if "delta_m" in params else ""


def _rotation_label(k: int, params: Mapping[str, Any]) -> str:
    return f"{math.degrees(float(params['delta_rad'])):+.1f} deg" if "delta_rad" in params else ""


# The six axis types: translation first (x, y, z), then rotation, as they have always been listed.
for _axis in AXES:
    register_spec(FailureTypeSpec(
        name=f"translation_{_axis}", mode="translation", priority=7, where="reach", axis=_axis,
        summary=f"adds delta_m metres to keyframe k's world position along {_axis}",
        patterns=(rf"(?:along|in|on) (?:the )?{_axis}(?:[- ]?axis| direction)?\b", rf"\b{_axis}[- ]offset",
                  rf"offset in {_axis}\b", *_TRANSLATION_PATTERNS[_axis]),
        ranges=(RangeParam("range_m", (0.04, 0.1), unit="m"),),
        placeholders=("axis", "distance", "direction"), fill=_translation_values, object_from_params=True,
        neutral={"axis": "one", "distance": "a few centimetres", "direction": "off target"},
        label=_translation_label, synthetic_phrase=_SYNTHETIC_TRANSLATION[_axis],
    ))
for _axis in AXES:
    register_spec(FailureTypeSpec(
        name=f"rotation_{_axis}", mode="rotation", priority=4, where="turn", axis=_axis,
        summary=f"adds delta_rad to keyframe k's {_ANGLE_NAMES[_axis]}",
        patterns=(rf"(?:about|around) (?:the )?{_axis}(?:[- ]?axis)?\b", *_ROTATION_PATTERNS[_axis]),
        ranges=(RangeParam("range_rad", (0.5, 1.57), unit="rad"),),
        placeholders=("axis", "angle_name", "angle", "rotation_direction"), fill=_rotation_values,
        neutral={"axis": "one", "angle_name": "angle", "angle": "a wrong angle", "rotation_direction": "the wrong way"},
        label=_rotation_label, synthetic_phrase=_SYNTHETIC_ROTATION[_axis],
    ))


def _previous_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    previous = tools.param("previous_keyframe")
    return {"previous_keyframe": str(previous),
            "previous_subtask": tools.subtask(previous, f"{spec.name} previous_keyframe")}


register_spec(FailureTypeSpec(
    name="no_rotation", mode="no_rotation", priority=3, where="after_first",
    summary="keyframe k keeps keyframe k-1's orientation",
    patterns=(
        r"(?:did not|didn't|does not|doesn't|never) (?:rotate|turn|re-?orient)", r"instead of (?:rotating|turning)",
        r"without (?:rotating|turning|re-?orienting)", r"\bno rotation\b", r"\bnew orientation\b",
        r"kept (?:its|the) (?:previous |old |earlier |same |last |prior )?(?:orientation|rotation)",
        r"(?:orientation|rotation) (?:was )?(?:unchanged|not changed|not updated)",
        r"fail(?:s|ed)? to (?:change|update|adjust) (?:its|the) (?:orientation|rotation)",
    ),
    placeholders=("previous_keyframe", "previous_subtask"), fill=_previous_values,
    neutral={"previous_keyframe": "the previous keyframe", "previous_subtask": "the previous step"},
    label=lambda k, params: f"keeps k{params.get('previous_keyframe', k - 1)} orientation",
    synthetic_phrase="the gripper kept its previous orientation and did not align with the {o}",
))


def _pair_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    pair = tools.param("pair")
    if not isinstance(pair, Sequence) or isinstance(pair, str) or len(pair) != 2:
        raise ValueError(f"{spec.name}: params pair must be [a, b], got {pair!r}")
    return {"first_subtask": tools.subtask(pair[0], f"{spec.name} pair[0]"),
            "second_subtask": tools.subtask(pair[1], f"{spec.name} pair[1]")}


def _pair_label(k: int, params: Mapping[str, Any]) -> str:
    if "pair" not in params:
        return ""
    a, b = params["pair"]
    return f"swapped k{a}<->k{b}"


register_spec(FailureTypeSpec(
    name="wrong_sequence", mode="wrong_action", priority=1, site="pairs",
    summary="swaps keyframes a < b; the failure is at a",
    patterns=(
        r"wrong (?:order|sequence)", r"out of (?:order|sequence)", r"\bswapped\b", r"before it had (?:done|finished)",
        r"in (?:the )?(?:reverse|incorrect) order",
        r"not (?:perform(?:ing)? |do(?:ing)? |follow(?:ing)? )?the (?:right|correct) (?:action )?(?:sequence|order)",
    ),
    placeholders=("first_subtask", "second_subtask"), fill=_pair_values, label=_pair_label,
    neutral={"first_subtask": "the earlier step", "second_subtask": "a later step"},
    synthetic_phrase="the robot performed the steps in the wrong order near the {o}",
))


def _object_values(spec: FailureTypeSpec, tools: TemplateTools) -> dict[str, str]:
    original = tools.describe(str(tools.param("original")))
    alternative = tools.describe(str(tools.param("alternative")))
    return {"original": original, "alternative": alternative, "object": original}


register_spec(FailureTypeSpec(
    name="wrong_object", mode="wrong_object", priority=2, site="alternatives",
    summary="re-anchors the listed keyframes from original onto alternative with the same relative pose",
    patterns=(
        r"wrong (?:object|item|block|cube|target)", r"\b(?:distractor|different object|another object)\b",
        r"\b(?:went for|handled) the\b.{0,80}\binstead of the\b", r"instead of the (?:target|correct|intended|right|requested)",
    ),
    placeholders=("original", "alternative"), fill=_object_values,
    held_body_rule="physics_wrong_object_held",
    neutral={"original": "target object", "alternative": "other object"},
    label=lambda k, params: f"{params.get('original')} -> {params['alternative']}" if "alternative" in params else "",
    synthetic_phrase="the robot moved to the {o} instead of the target object",
))
del _axis
