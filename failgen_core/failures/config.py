"""Failure configs (YAML, validated): which failure types may be injected where, with which ranges.

A config lists entries; each entry names a failure type, where it may be injected and its
parameter ranges. Generation enumerates every listed variant (a keyframe, a swapped pair or an
alternative object) for every seed; the only randomness is the sampled parameter, drawn from a
generator seeded by (task, seed, variant), so a plan always yields the same episodes.

Each type's spec (:mod:`failgen_core.failures.spec`) says which fields its entries use: a list of
``keyframes``, swapped ``pairs``, or an ``original`` with its ``alternatives``, and the ranges it
samples from (``range_m: [0.03, 0.1]``). The packaged configs in ``library/`` are examples.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    create_model,
    field_validator,
    model_validator,
)

from failgen_core.failures.spec import REGISTRY, RangeParam, RegistryView, registry_version
from failgen_core.failures.types import FAILURE_CLASSES
from failgen_core.tasks.schema import TaskFileError, TaskSpec, format_validation_error, load_yaml_file

LIBRARY_DIR = Path(__file__).with_name("library")
# The sampled ranges of every registered type: FailureEntry field -> its spec (name, default).
RANGES: Mapping[str, RangeParam] = RegistryView(lambda: {r.name: r for spec in REGISTRY.values() for r in spec.ranges})


class _EntryFields(BaseModel):
    """The fields of a failure entry that every type shares; the range fields come from the specs."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: str
    keyframes: list[int] = Field(default_factory=list)  # injection keyframes (alternatives site: re-anchored)
    pairs: list[tuple[int, int]] = Field(default_factory=list)  # pairs site: swapped keyframes
    original: str | None = None  # alternatives site: the object the task uses
    alternatives: list[str] = Field(default_factory=list)  # alternatives site: look-alikes to use instead

    @field_validator("type")
    @classmethod
    def _known(cls, v: str) -> str:
        if v not in REGISTRY:
            raise ValueError(f"unknown failure type {v!r}; expected one of {', '.join(REGISTRY)}")
        return v

    @model_validator(mode="after")
    def _shape(self) -> _EntryFields:
        site = REGISTRY[self.type].site
        if site == "pairs":
            if not self.pairs:
                raise ValueError(f"{self.type} needs 'pairs' (a list of [a, b] with a < b)")
            for a, b in self.pairs:
                if not a < b:
                    raise ValueError(f"{self.type} pair [{a}, {b}]: expected a < b")
        elif site == "alternatives":
            if self.original is None or not self.alternatives:
                raise ValueError(f"{self.type} needs 'original' and a non-empty 'alternatives' list")
        elif not self.keyframes:
            raise ValueError(f"{self.type} needs a non-empty 'keyframes' list")
        return self


class _ConfigFields(BaseModel):
    """The failure config of one task: its name and its entries (the entry model follows the registry)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    task: str


_MODELS: dict[int, tuple[type[BaseModel], type[BaseModel]]] = {}


def _ordered_range(cls: type[BaseModel], v: tuple[float, float]) -> tuple[float, float]:
    """A range field's check (a field validator, so an error names ``failures[i].<field>``)."""
    if v[0] < 0 or v[1] < v[0]:
        raise ValueError(f"expected 0 <= low <= high, got {list(v)}")
    return v


def config_models() -> tuple[type[BaseModel], type[BaseModel]]:
    """The ``FailureEntry`` and ``FailureConfig`` models of the registered types.

    Built on first use and again whenever a type is registered or removed, so a config may name a
    type (and set a range) that was registered after this module was imported.
    """
    version = registry_version()
    if version not in _MODELS:
        range_names = [r.name for r in RANGES.values()]
        validators = {"_ordered": field_validator(*range_names)(classmethod(_ordered_range))} if range_names else {}
        entry = create_model(
            "FailureEntry",
            __base__=_EntryFields,
            __module__=__name__,
            __validators__=validators,
            __doc__="One failure type and where / how it may be injected (range fields: the types' sampled ranges).",
            **{r.name: (tuple[int, int] if r.integer else tuple[float, float], r.default) for r in RANGES.values()},
        )
        config = create_model("FailureConfig", __base__=_ConfigFields, __module__=__name__,
                              __doc__="The failure config of one task.", failures=(list[entry], ...))
        _MODELS.clear()
        _MODELS[version] = (entry, config)
    return _MODELS[version]


def parse_config(data: Any) -> Any:
    """A :class:`FailureConfig` validated against the registered types.

    Raises:
        pydantic.ValidationError: a field is unknown, missing or malformed.
    """
    return config_models()[1].model_validate(data)


if TYPE_CHECKING:  # what readers and type checkers see; at run time the names are config_models()'s
    FailureEntry = _EntryFields

    class FailureConfig(_ConfigFields):
        failures: list[_EntryFields]


def __getattr__(name: str) -> Any:
    # FailureEntry and FailureConfig are the models of the current registry (see config_models).
    if name == "FailureEntry":
        return config_models()[0]
    if name == "FailureConfig":
        return config_models()[1]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class FailureVariant:
    """One enumerated injection site: a type at a keyframe, a swapped pair or an alternative."""

    failure_type: str
    keyframe: int  # the keyframe where the failure is (pairs site: a; alternatives site: first re-anchored)
    entry: FailureEntry
    pair: tuple[int, int] | None = None
    alternative: str | None = None

    @property
    def mode(self) -> str:
        """The AHA failure mode of this variant's type."""
        return REGISTRY[self.failure_type].mode

    def key(self) -> dict[str, Any]:
        """The planned spec (JSON-able): what identifies this variant (its type class adds its fields)."""
        out: dict[str, Any] = {"type": self.failure_type, "keyframe": self.keyframe}
        out.update(FAILURE_CLASSES[self.failure_type].spec_extras(self.entry, self))
        return out


def _anchored_on(task: TaskSpec, name: str) -> list[int]:
    return [i for i, kf in enumerate(task.keyframes) if kf.anchor == name]


def validate_against_task(config: FailureConfig, task: TaskSpec, path: Path) -> None:
    """Check keyframe indices, pairs and object names against the task.

    Raises:
        TaskFileError: naming the file and the key path.
    """
    k_count = len(task.keyframes)
    if config.task != task.name:
        raise TaskFileError(f"{path}: task: expected {task.name!r}, got {config.task!r}")
    for i, entry in enumerate(config.failures):
        where = f"{path}: failures[{i}]"
        for j, k in enumerate(entry.keyframes):
            if not 0 <= k < k_count:
                raise TaskFileError(f"{where}.keyframes[{j}]: keyframe {k} out of range 0..{k_count - 1}")
            if REGISTRY[entry.type].where == "close" and task.keyframes[k].gripper != "close":
                raise TaskFileError(f"{where}.keyframes[{j}]: {entry.type} needs a keyframe that closes the gripper")
        for j, (a, b) in enumerate(entry.pairs):
            if not (0 <= a < k_count and 0 <= b < k_count):
                raise TaskFileError(f"{where}.pairs[{j}]: keyframes out of range 0..{k_count - 1}")
        if REGISTRY[entry.type].site == "alternatives":
            names = task.body_names
            if entry.original not in names:
                raise TaskFileError(f"{where}.original: unknown body {entry.original!r}")
            for j, alt in enumerate(entry.alternatives):
                if alt not in names or alt == entry.original:
                    raise TaskFileError(f"{where}.alternatives[{j}]: expected another body of the task, got {alt!r}")
            if not entry.keyframes and not _anchored_on(task, entry.original):
                raise TaskFileError(f"{where}.original: no keyframe is anchored on {entry.original!r}")


def load_failure_config(path: str | Path, task: TaskSpec) -> FailureConfig:
    """Load and validate a failure config for ``task``.

    Raises:
        TaskFileError: naming the file, the key path and what was expected.
    """
    path = Path(path)
    data = load_yaml_file(path)
    if not isinstance(data, dict):
        raise TaskFileError(f"{path}: <root>: expected a mapping with 'task' and 'failures'")
    try:
        config = parse_config(data)
    except ValidationError as exc:
        raise TaskFileError(format_validation_error(path, exc)) from None
    validate_against_task(config, task, path)
    return config


def config_path_for(task_name: str, directory: Path = LIBRARY_DIR) -> Path:
    """Where the packaged failure config of a task lives."""
    return directory / f"{task_name}.yaml"


def failure_config_for(task: TaskSpec, directory: Path | None = None) -> FailureConfig:
    """The task's failure config from ``directory`` (default: the packaged library), else the full default."""
    path = config_path_for(task.name, directory or LIBRARY_DIR)
    if path.exists():
        return load_failure_config(path, task)
    return default_config(task)


def _held_keyframes(task: TaskSpec) -> list[int]:
    """Keyframes whose motion runs while the gripper holds what it closed on."""
    graspable = {o.name for o in task.objects} | {f.name for f in task.fixtures if f.kind in ("drawer", "lidbox", "door", "knob")}
    held, holding = [], False
    for k, kf in enumerate(task.keyframes):
        if holding:
            held.append(k)
        if kf.gripper == "close":
            holding = kf.anchor in graspable
        elif kf.gripper == "open":
            holding = False
    return held


def _applies_at(where: str | None, task: TaskSpec) -> list[int]:
    """The keyframes where a keyframe-site type applies (see ``failgen_core.failures.spec.Where``)."""
    ks = list(range(len(task.keyframes)))
    if where == "close":
        return [k for k, kf in enumerate(task.keyframes) if kf.gripper == "close"]
    if where == "held":
        return _held_keyframes(task)
    if where == "after_first":
        return ks[1:]  # k = 0 has no previous keyframe
    return ks


def _lookalike_entries(name: str, task: TaskSpec) -> list[dict[str, Any]]:
    """Entries of an alternatives-site type: each task body re-anchored onto its look-alikes."""
    kinds = {o.name: ("object", o.shape) for o in task.objects}
    kinds.update({f.name: ("fixture", f.kind) for f in task.fixtures})
    distractor = {o.name for o in task.objects if o.distractor}
    entries = []
    for body in task.body_names:
        if body in distractor or not _anchored_on(task, body):
            continue
        category = kinds[body][0]
        same = [n for n in task.body_names if n != body and kinds[n][0] == category
                and (category == "object" or kinds[n][1] == kinds[body][1])]
        if same:
            entries.append({"type": name, "original": body, "alternatives": same})
    return entries


def default_config(task: TaskSpec) -> FailureConfig:
    """Every type at every keyframe where it applies: what the sweeper tries."""
    ks = list(range(len(task.keyframes)))
    entries: list[dict[str, Any]] = []
    for name, spec in REGISTRY.items():
        if spec.site == "pairs":
            if len(ks) > 1:
                entries.append({"type": name, "pairs": [[k, k + 1] for k in ks[:-1]]})
        elif spec.site == "alternatives":
            entries.extend(_lookalike_entries(name, task))
        elif keyframes := _applies_at(spec.where, task):
            entries.append({"type": name, "keyframes": keyframes})
    return parse_config({"task": task.name, "failures": entries})


def enumerate_variants(config: FailureConfig, task: TaskSpec, types: set[str] | None = None) -> list[FailureVariant]:
    """Every injection site of a config (optionally only some types), in config order."""
    out: list[FailureVariant] = []
    for entry in config.failures:
        if types is not None and entry.type not in types:
            continue
        site = REGISTRY[entry.type].site
        if site == "pairs":
            out.extend(FailureVariant(entry.type, a, entry, pair=(a, b)) for a, b in entry.pairs)
        elif site == "alternatives":
            listed = entry.keyframes or _anchored_on(task, entry.original or "")
            out.extend(FailureVariant(entry.type, min(listed), entry, alternative=alt)
                       for alt in usable_alternatives(task, entry, listed))
        else:
            out.extend(FailureVariant(entry.type, k, entry) for k in entry.keyframes)
    return out


def usable_alternatives(task: TaskSpec, entry: FailureEntry, listed: list[int]) -> list[str]:
    """The alternatives of an alternatives-site entry (wrong object) that make a meaningful example.

    Never the body the hand holds at one of the re-anchored keyframes (the robot would chase the
    object it carries); and when the list names look-alike distractors, only those (re-anchoring onto
    another task object is a different mistake: doing the right step on the wrong part of the task).
    """
    from failgen_core.outcomes import holding

    held = holding(task)
    carried = {held[k - 1] for k in listed if k > 0} | {held[k] for k in listed if task.keyframes[k].gripper != "close"}
    alternatives = [a for a in entry.alternatives if a not in carried]
    distractors = {o.name for o in task.objects if o.distractor}
    preferred = [a for a in alternatives if a in distractors]
    return preferred or alternatives


def variant_rng(task_name: str, seed: int, key: dict[str, Any]) -> np.random.Generator:
    """The parameter sampler of one (task, seed, variant)."""
    digest = hashlib.sha256(repr((task_name, seed, sorted(key.items()))).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def sample_params(variant: FailureVariant, task: TaskSpec, seed: int) -> dict[str, Any]:
    """The sampled parameters of a variant for ``seed`` (recorded with the episode)."""
    rng = variant_rng(task.name, seed, variant.key())
    kf = task.keyframes[variant.keyframe]
    anchor = kf.anchor if kf.anchor not in ("world", "gripper") else None
    return FAILURE_CLASSES[variant.failure_type].sample(variant, task, rng, anchor)


def dump_config(config: FailureConfig) -> str:
    """YAML text of a config (compact flow style per entry)."""
    import yaml

    def clean(entry: FailureEntry) -> dict[str, Any]:
        data = entry.model_dump(exclude_defaults=True)
        data["type"] = entry.type
        return {k: (list(map(list, v)) if k == "pairs" else (list(v) if isinstance(v, tuple) else v))
                for k, v in sorted(data.items(), key=lambda kv: kv[0] != "type")}

    body = {"task": config.task, "failures": [clean(e) for e in config.failures]}
    return yaml.safe_dump(body, sort_keys=False, default_flow_style=None, width=110)
