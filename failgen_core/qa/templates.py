"""Answer templates: the explanation text of each QA pair, loaded from YAML.

A template set gives, for each registered failure type (:mod:`failgen_core.failures.spec`), a ``terse`` and a ``descriptive``
sentence, plus the answers for a successful sub-task (``success``) and for a sub-task that comes
after the failed one (``after_failure``). A type whose spec brings its own ``templates`` may be left
out of a file; its spec's sentences are used (and checked the same way). Sentences are ``str.format`` templates with named
placeholders; which names a template may use depends on its key (:data:`PLACEHOLDERS`), and a
template naming anything else is refused when the file is loaded, not when the first answer is
written.

Label convention: AHA's evaluation reads the label as the word before the first comma. Failure
answers must therefore start with "No," and success answers with "Yes," (or be exactly "Yes");
"Yes." would read as "yes." and is refused at load time. See :func:`~failgen_core.qa.labels.answer_label`.

The packaged ``default.yaml`` writes parameters (distance, direction, angle, objects) into the
descriptive variant; ``terse_only.yaml`` is a fixed-sentence set in the style of AHA's answers.
Users load their own file with ``load_templates(path)``.

Geometry words assume the project's world frame: the robot base at the origin facing +x, +y to
its left, +z up. Rotation senses follow the right-hand rule about the named axis ("counter-clockwise"
for a positive angle); for yaw this is counter-clockwise seen from above.
"""

from __future__ import annotations

import dataclasses
import string
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError, create_model

from failgen_core.dataset.vocabulary import FAILURE_TYPES
from failgen_core.errors import FailAtlasError
from failgen_core.failures.spec import (
    REGISTRY,
    FailureTypeSpec,
    RegistryView,
    format_angle,
    format_distance,
    registry_version,
)
from failgen_core.qa._text import as_clause, stable_index
from failgen_core.qa.labels import answer_label

__all__ = [
    "DEFAULT_TEMPLATES_PATH",
    "FAILURE_TYPES",
    "PLACEHOLDERS",
    "AnswerContext",
    "TemplateError",
    "TemplateSet",
    "Variants",
    "describe_object",
    "format_angle",
    "format_distance",
    "load_templates",
    "neutral_values",
    "placeholder_values",
]

DEFAULT_TEMPLATES_PATH = Path(__file__).with_name("default.yaml")


Variant = Literal["terse", "descriptive"]
VARIANTS: tuple[str, ...] = ("terse", "descriptive")

_COMMON = ("subtask_text", "object")
_FAILED = (*_COMMON, "outcome")  # failure answers may also say what the frames show (measured)
_FALLBACK_OBJECT = "object"  # templates say "the {object}", so this reads "the object"

#: Placeholder names each template key may use. Failure types are keyed by name (each spec adds its
#: own to the common ones); "success" and "after_failure" are the two non-failure answers.
PLACEHOLDERS: Mapping[str, frozenset[str]] = RegistryView(lambda: {
    "success": frozenset(_COMMON),
    "after_failure": frozenset((*_FAILED, "failed_subtask_text")),
    "earlier_cause": frozenset((*_FAILED, "cause", "cause_subtask_text")),
    "observed": frozenset(_FAILED),
    **{name: frozenset((*_FAILED, *spec.placeholders)) for name, spec in REGISTRY.items()},
})
# Words for the placeholders every failure answer has, when nothing about the episode is known.
_NEUTRAL: Mapping[str, str] = {
    "object": _FALLBACK_OBJECT, "outcome": "the sub-task did not succeed",
    "failed_subtask_text": "an earlier sub-task", "cause": "an earlier step went wrong",
    "cause_subtask_text": "an earlier sub-task",
}
# Used when a file gives no earlier_cause / observed answers (older template files).
_DEFAULT_EARLIER = ("No, {outcome}: the cause lies in an earlier sub-task, when the robot was to {cause_subtask_text}, "
                    "{cause}, so it failed to {subtask_text}.",)
_DEFAULT_OBSERVED = ("No, {outcome}, so the robot failed to {subtask_text}.",)
SHOWN_MIN_M = 0.01  # a realised offset shorter than this (or not the largest axis) is not what the head blames


class TemplateError(FailAtlasError, ValueError):
    """A template file is malformed; the message names the file, the key path and the problem."""


# --------------------------------------------------------------------------------------------
# Answer context and the values of the placeholders


@dataclass(frozen=True)
class AnswerContext:
    """What an answer may talk about: the sub-task, the objects and the sampled parameters.

    The generator builds one per QA pair. Only ``subtask_text`` is always needed; the rest is
    needed by the failure types that use it (a missing value raises ``ValueError`` naming it).
    """

    subtask_text: str  # paraphrase of the sub-task this answer is about (as chosen for the question)
    object: str | None = None  # object involved (a description, or a name found in object_descriptions)
    params: Mapping[str, Any] = field(default_factory=dict)  # the episode's sampled failure parameters
    object_descriptions: Mapping[str, str] = field(default_factory=dict)  # object name -> "red block"
    subtask_texts: Sequence[str] = ()  # chosen paraphrase of every sub-task, by index
    subtask: int | None = None  # index of the sub-task answered
    failed_subtask: int | None = None  # first failed sub-task of the episode; None for nominal
    # What the recorded state shows (failgen_core.outcomes): "outcome" (a clause for the failed
    # sub-task) and realised quantities (delta_m, delta_rad) that replace the commanded ones in the
    # descriptive variant; the terse variant keeps the commanded perturbation.
    measured: Mapping[str, Any] = field(default_factory=dict)
    seed: int | None = None  # the episode's seed: picks among a key's paraphrases (None: from the sub-task texts)

    @property
    def after_failure(self) -> bool:
        """True when this sub-task comes after the failed one (its answer blames the earlier failure)."""
        return (
            self.subtask is not None
            and self.failed_subtask is not None
            and self.subtask > self.failed_subtask
        )


def describe_object(name: str | None, descriptions: Mapping[str, str]) -> str | None:
    """Words for an object name: its description, else the name with underscores as spaces.

    Args:
        name: Object name as used in the task file, or ``None``.
        descriptions: Object name to description ("red_block" -> "red block").

    Returns:
        The description, or ``None`` when ``name`` is ``None``.
    """
    if name is None:
        return None
    if name in descriptions:
        return descriptions[name]
    return name.replace("_", " ").strip()


def _param(context: AnswerContext, failure_type: str, key: str) -> Any:
    if key not in context.params or context.params[key] is None:
        raise ValueError(f"{failure_type}: params lack {key!r} (got {dict(context.params)})")
    return context.params[key]


def _subtask_text(context: AnswerContext, index: Any, what: str) -> str:
    if not isinstance(index, int) or isinstance(index, bool):
        raise ValueError(f"{what}: expected a sub-task index, got {index!r}")
    if not 0 <= index < len(context.subtask_texts):
        raise ValueError(
            f"{what}: sub-task {index} has no text (context.subtask_texts has {len(context.subtask_texts)} entries)"
        )
    return as_clause(context.subtask_texts[index])


class _Tools:
    """What a spec's filler reads from the context (:class:`failgen_core.failures.spec.TemplateTools`)."""

    def __init__(self, key: str, context: AnswerContext) -> None:
        self.key, self.context = key, context

    def param(self, key: str) -> Any:
        return _param(self.context, self.key, key)

    def subtask(self, index: Any, what: str) -> str:
        return _subtask_text(self.context, index, what)

    def describe(self, name: str) -> str:
        described = describe_object(name, self.context.object_descriptions)
        assert described is not None
        return described


def placeholder_values(key: str, context: AnswerContext) -> dict[str, str]:
    """The values of every placeholder that templates of ``key`` may use.

    Args:
        key: A failure type, ``"success"`` or ``"after_failure"``.
        context: The answer context.

    Returns:
        Placeholder name to text; its keys are exactly ``PLACEHOLDERS[key]``.

    Raises:
        ValueError: ``key`` is unknown, or the context lacks a value that ``key`` needs.
    """
    if key not in PLACEHOLDERS:
        raise ValueError(f"unknown template key {key!r} (known: {', '.join(PLACEHOLDERS)})")
    spec = REGISTRY.get(key)
    object_name = context.params.get("object") if spec is not None and spec.object_from_params else None
    obj = describe_object(object_name, context.object_descriptions) or describe_object(
        context.object, context.object_descriptions
    )
    values: dict[str, str] = {
        "subtask_text": as_clause(context.subtask_text),
        "object": obj or _FALLBACK_OBJECT,
    }
    if "outcome" in PLACEHOLDERS[key]:
        values["outcome"] = str(context.measured.get("outcome") or _NEUTRAL["outcome"])
    if key == "after_failure":
        if context.failed_subtask is None:
            raise ValueError("after_failure: context.failed_subtask is None")
        values["failed_subtask_text"] = _subtask_text(context, context.failed_subtask, "after_failure")
    elif spec is not None:
        values.update(spec.fill(spec, _Tools(key, context)))
    return values


def neutral_values(key: str) -> dict[str, str]:
    """Words for every placeholder of ``key`` except ``subtask_text`` when the episode is not known.

    A classifier (the baseline) writes its answer with these: "a few centimetres", "the wrong way".

    Raises:
        ValueError: ``key`` is unknown.
    """
    if key not in PLACEHOLDERS:
        raise ValueError(f"unknown template key {key!r} (known: {', '.join(PLACEHOLDERS)})")
    spec = REGISTRY.get(key)
    words = {**_NEUTRAL, **(spec.neutral if spec is not None else {})}
    return {name: words[name] for name in PLACEHOLDERS[key] if name != "subtask_text"}


# --------------------------------------------------------------------------------------------
# The YAML schema


class _VariantsModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    terse: str
    descriptive: str | list[str]  # one answer, or paraphrases with the same placeholders (one is chosen by seed)
    commanded: str | list[str] | None = None  # when the realised offset does not show the perturbation
    cause: str | None = None  # a clause naming this perturbation when it caused a later sub-task's failure


class _AnswersModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    descriptive: str | list[str]


_FILE_MODELS: dict[int, type[BaseModel]] = {}


def _file_model() -> type[BaseModel]:
    """The schema of a template file for the registered types (rebuilt when a type is registered).

    Every type needs its entry under ``failures`` unless its spec brings its own templates.
    """
    version = registry_version()
    if version not in _FILE_MODELS:
        failures = create_model(
            "_FailuresModel",
            __config__=ConfigDict(extra="forbid", strict=True),
            **{name: ((_VariantsModel | None, None) if spec.templates else (_VariantsModel, ...))
               for name, spec in REGISTRY.items()},
        )
        _FILE_MODELS.clear()
        _FILE_MODELS[version] = create_model(
            "_TemplateFileModel",
            __config__=ConfigDict(extra="forbid", strict=True),
            name=(str, ...),
            description=(str, ""),
            success=(_VariantsModel, ...),
            after_failure=(_VariantsModel, ...),
            earlier_cause=(_AnswersModel | None, None),
            observed=(_AnswersModel | None, None),
            failures=(failures, ...),
        )
    return _FILE_MODELS[version]


_TOP_KEYS = ("name", "description", "success", "after_failure", "earlier_cause", "observed", "failures")


def _describe_error(error: Mapping[str, Any]) -> str:
    loc = ".".join(str(part) for part in error["loc"]) or "<top level>"
    kind = error["type"]
    parent = error["loc"][:-1]
    if kind == "missing":
        return f"{loc}: missing key"
    if kind == "extra_forbidden":
        if parent == ("failures",):
            return f"{loc}: unknown failure type (expected one of: {', '.join(FAILURE_TYPES)})"
        if not parent:
            return f"{loc}: unknown key (expected one of: {', '.join(_TOP_KEYS)})"
        return f"{loc}: unknown key (expected: {', '.join(VARIANTS)})"
    got = error.get("input")
    if kind in ("string_type", "model_type", "model_attributes_type", "dict_type"):
        expected = "a string" if kind == "string_type" else "a mapping"
        return f"{loc}: expected {expected}, got {type(got).__name__} {got!r}"
    return f"{loc}: {error['msg']}"


@dataclass(frozen=True)
class Variants:
    """The terse and descriptive template of one answer key."""

    terse: str
    descriptive: str  # the first paraphrase
    paraphrases: tuple[str, ...] = ()  # every descriptive paraphrase (the first is ``descriptive``)
    commanded: tuple[str, ...] = ()  # descriptive answers naming the commanded offset, not the realised one
    cause: str | None = None  # clause for a later failure this perturbation caused

    def all_descriptive(self) -> tuple[str, ...]:
        """Every descriptive paraphrase."""
        return self.paraphrases or (self.descriptive,)

    def get(self, variant: str) -> str:
        """The template of ``variant`` ("terse" or "descriptive")."""
        if variant == "terse":
            return self.terse
        if variant == "descriptive":
            return self.descriptive
        raise ValueError(f"unknown answer variant {variant!r} (expected one of: {', '.join(VARIANTS)})")


_FORMATTER = string.Formatter()


def _check_template(source: str, key_path: str, key: str, text: str) -> None:
    """Refuse unknown placeholders, format syntax errors and answers whose label would misparse."""
    expected_label = "yes" if key == "success" else "no"
    try:
        parts = list(_FORMATTER.parse(text))
    except ValueError as exc:
        raise TemplateError(f"{source}: {key_path}: bad placeholder syntax ({exc}) in {text!r}") from None
    allowed = PLACEHOLDERS[key]
    for _, name, spec, conversion in parts:
        if name is None:
            continue
        if not name.isidentifier():
            raise TemplateError(
                f"{source}: {key_path}: placeholder {{{name}}} must be a plain name "
                f"(allowed: {', '.join(sorted(allowed))})"
            )
        if name not in allowed:
            raise TemplateError(
                f"{source}: {key_path}: unknown placeholder {{{name}}} (allowed for {key}: {', '.join(sorted(allowed))})"
            )
        if spec or conversion:
            raise TemplateError(
                f"{source}: {key_path}: placeholder {{{name}}} must not have a format spec or conversion "
                "(values are already text)"
            )
    # The label word must be literal text, before any placeholder, or a value could change it.
    literal_head = parts[0][0] if parts else ""
    has_placeholder = any(name is not None for _, name, _, _ in parts)
    if "," not in literal_head and has_placeholder:
        ok = False
    else:
        ok = answer_label(literal_head) == expected_label
    if not ok:
        word = expected_label.capitalize()
        raise TemplateError(
            f"{source}: {key_path}: a {'success' if key == 'success' else 'failure'} answer must start with "
            f'"{word}," so that the word before the first comma reads "{expected_label}"; got {text!r}'
        )


def _check_cause(source: str, key_path: str, key: str, text: str) -> None:
    """A cause clause: placeholders of its type only (it is a clause, so it has no label word)."""
    try:
        parts = list(_FORMATTER.parse(text))
    except ValueError as exc:
        raise TemplateError(f"{source}: {key_path}: bad placeholder syntax ({exc}) in {text!r}") from None
    allowed = PLACEHOLDERS[key]
    for _, name, _, _ in parts:
        if name is not None and name not in allowed:
            raise TemplateError(
                f"{source}: {key_path}: unknown placeholder {{{name}}} (allowed for {key}: {', '.join(sorted(allowed))})"
            )


_SPEC_VARIANTS: dict[str, tuple[FailureTypeSpec, Variants]] = {}


def _spec_variants(key: str) -> Variants | None:
    """The checked templates a registered type's spec brings, or None (no such type, or none given)."""
    spec = REGISTRY.get(key)
    if spec is None or not spec.templates:
        return None
    cached = _SPEC_VARIANTS.get(key)
    if cached is None or cached[0] is not spec:
        for variant in VARIANTS:
            _check_template(f"failure type {key} (its spec)", f"templates.{variant}", key, spec.templates[variant])
        cached = (spec, Variants(terse=spec.templates["terse"], descriptive=spec.templates["descriptive"]))
        _SPEC_VARIANTS[key] = cached
    return cached[1]


def _offset_shown(failure_type: str, measured: Mapping[str, Any]) -> bool:
    """Whether the realised offset shows a translation: at least 1 cm, along the type's axis, its largest axis."""
    spec = REGISTRY.get(failure_type)
    offset = measured.get("reached_offset_m")
    if spec is None or spec.mode != "translation" or spec.axis is None or offset is None:
        return True
    axis = "xyz".index(spec.axis)
    size = [abs(float(v)) for v in offset]
    return size[axis] >= SHOWN_MIN_M and size[axis] >= max(size)


@dataclass(frozen=True)
class TemplateSet:
    """A validated set of answer templates (see the module docstring for the file layout)."""

    name: str  # set name, recorded in dataset.json
    description: str  # free text from the file
    source: str  # file it was loaded from
    success: Variants
    after_failure: Variants
    failures: Mapping[str, Variants]  # one entry per failure type registered when it was loaded
    earlier_cause: tuple[str, ...] = _DEFAULT_EARLIER  # a failure whose cause lies in an earlier sub-task
    observed: tuple[str, ...] = _DEFAULT_OBSERVED  # a failure measured before the perturbation (no cause to name)

    def variants(self, failure_type: str) -> Variants | None:
        """The templates of a failure type: the file's, else its spec's (also for a type registered
        after this set was loaded); None for a type this set cannot answer."""
        return self.failures.get(failure_type) or _spec_variants(failure_type)

    def template(self, key: str, variant: str = "descriptive") -> str:
        """The raw template of a key ("success", "after_failure" or a failure type) and variant."""
        if key == "success":
            return self.success.get(variant)
        if key == "after_failure":
            return self.after_failure.get(variant)
        variants = self.variants(key)
        if variants is None:
            raise ValueError(f"unknown failure type {key!r} (known: {', '.join(FAILURE_TYPES)})")
        return variants.get(variant)

    def answer(
        self, *, label: str, failure_type: str, context: AnswerContext, variant: str = "descriptive"
    ) -> str:
        """The answer text of one QA pair.

        "yes" gives the success answer. "no" gives the failure type's answer, or the
        ``after_failure`` answer when ``context.subtask > context.failed_subtask``.

        Args:
            label: "yes" or "no" (see :func:`~failgen_core.qa.labels.label_for`).
            failure_type: The episode's failure type; ignored for "yes" ("none" is fine there).
            context: What the answer talks about.
            variant: "descriptive" (with parameters) or "terse".

        Returns:
            The filled answer; its :func:`answer_label` equals ``label``.

        Raises:
            ValueError: Unknown label, variant or failure type, or the context lacks a value the
                template needs.
        """
        return self.answer_choice(label=label, failure_type=failure_type, context=context, variant=variant)[0]

    def answer_choice(
        self, *, label: str, failure_type: str, context: AnswerContext, variant: str = "descriptive"
    ) -> tuple[str, str]:
        """The answer text of one QA pair and the id of the template it was written from.

        The id is ``key.variant.index`` ("rotation_y.descriptive.2", "earlier_cause.1"): which
        paraphrase the seed chose, so that a dataset can record it per answer.

        A descriptive failure answer describes the asked sub-task: where the perturbation was
        injected at an earlier sub-task (``measured["keyframe"]``), it is an ``earlier_cause``
        answer that names that sub-task and what it did; where the failure was measured before the
        perturbation, an ``observed`` answer says only what the frames show. A translation whose
        realised offset is under 1 cm or not along the largest axis is stated as commanded.
        """
        if label == "yes":
            key = "success"
        elif label == "no":
            if context.after_failure:
                key = "after_failure"
            elif self.variants(failure_type) is not None:
                key = failure_type
            else:
                raise ValueError(
                    f"label 'no' needs a failure type, got {failure_type!r} (known: {', '.join(FAILURE_TYPES)})"
                )
        else:
            raise ValueError(f"label must be 'yes' or 'no', got {label!r}")
        if variant not in VARIANTS:
            raise ValueError(f"unknown answer variant {variant!r} (expected one of: {', '.join(VARIANTS)})")
        if variant == "terse" or key in ("success", "after_failure"):
            options = self._variants_of(key).all_descriptive() if variant == "descriptive" else (
                self.template(key, variant),)
            index = self._pick(options, key, context)
            values = placeholder_values(key, context)
            return options[index].format_map(values), f"{key}.{variant}.{index}"
        measured = context.measured
        injected = measured.get("keyframe")
        variants = self._variants_of(key)
        if isinstance(injected, int) and context.subtask is not None and injected != context.subtask:
            base = placeholder_values(key, self._realised(context))
            if injected > context.subtask or not variants.cause:
                index = self._pick(self.observed, "observed", context)
                return self.observed[index].format_map(base), f"observed.{index}"
            values = {**base, "cause": variants.cause.format_map(base),
                      "cause_subtask_text": _subtask_text(context, injected, "earlier_cause")}
            index = self._pick(self.earlier_cause, "earlier_cause", context)
            return self.earlier_cause[index].format_map(values), f"earlier_cause.{index}"
        options, which = variants.all_descriptive(), "descriptive"
        if variants.commanded and not _offset_shown(failure_type, measured):
            options, which = variants.commanded, "commanded"
            values = placeholder_values(key, context)
        else:
            values = placeholder_values(key, self._realised(context))
        index = self._pick(options, f"{key}.{which}", context)
        return options[index].format_map(values), f"{key}.{which}.{index}"

    def _variants_of(self, key: str) -> Variants:
        if key == "success":
            return self.success
        if key == "after_failure":
            return self.after_failure
        variants = self.variants(key)
        assert variants is not None
        return variants

    @staticmethod
    def _realised(context: AnswerContext) -> AnswerContext:
        realised = {k: v for k, v in context.measured.items() if k in ("delta_m", "delta_rad") and v is not None}
        return dataclasses.replace(context, params={**context.params, **realised}) if realised else context

    @staticmethod
    def _pick(options: Sequence[str], salt: str, context: AnswerContext) -> int:
        if len(options) == 1:
            return 0
        if context.seed is None:
            seed = stable_index(seed=0, subtask=0, count=2**31, salt="|".join(context.subtask_texts) or context.subtask_text)
            return stable_index(seed=seed, subtask=context.subtask or 0, count=len(options), salt=salt)
        # Successive seeds of one failure (same task, type, perturbed keyframe and asked sub-task)
        # write the same measured slots; stepping through the paraphrases from a start drawn per
        # (key, keyframe, sub-task, task) gives them different sentences until the paraphrases run
        # out, where independent draws would repeat one early. The task is known by its bodies and
        # sub-task count (the sub-task texts themselves change with the seed): composed tasks share
        # sub-tasks ("pick up the green bar"), and their starts differ.
        task = "|".join(sorted(context.object_descriptions)) + f"|{len(context.subtask_texts)}"
        start = stable_index(seed=0, subtask=context.subtask or 0, count=len(options),
                             salt=f"{salt}|{context.measured.get('keyframe')}|{task}")
        return (start + context.seed) % len(options)

    def terse(self, *, label: str, failure_type: str, context: AnswerContext) -> str:
        """The terse variant of :meth:`answer`."""
        return self.answer(label=label, failure_type=failure_type, context=context, variant="terse")

    def answer_pair(self, *, label: str, failure_type: str, context: AnswerContext) -> tuple[str, str]:
        """Both variants at once: ``(descriptive, terse)``, as ``QARecord.explanation`` and ``terse_explanation``."""
        return (
            self.answer(label=label, failure_type=failure_type, context=context, variant="descriptive"),
            self.answer(label=label, failure_type=failure_type, context=context, variant="terse"),
        )


def load_templates(path: str | Path | None = None) -> TemplateSet:
    """Load and validate a template set from YAML.

    Args:
        path: A YAML file; ``None`` loads the packaged ``default.yaml``.

    Returns:
        The validated template set.

    Raises:
        TemplateError: The file cannot be read or parsed, a key is missing or unknown, a value has
            the wrong type, a template uses an unknown placeholder, or an answer does not start with
            its label word. The message names the file and the key path.
    """
    file = DEFAULT_TEMPLATES_PATH if path is None else Path(path)
    source = str(file)
    try:
        raw = yaml.safe_load(file.read_text(encoding="utf-8"))
    except OSError as exc:
        raise TemplateError(f"{source}: cannot read template file ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise TemplateError(
            f"{source}: invalid YAML{where}: {getattr(exc, 'problem', None) or exc}"
        ) from None
    if not isinstance(raw, dict):
        raise TemplateError(f"{source}: <top level>: expected a mapping with keys {', '.join(_TOP_KEYS)}")
    try:
        model: Any = _file_model().model_validate(raw)
    except ValidationError as exc:
        problems = "; ".join(_describe_error(error) for error in exc.errors())
        raise TemplateError(f"{source}: {problems}") from None

    def as_list(value: str | list[str] | None) -> tuple[str, ...]:
        return () if value is None else ((value,) if isinstance(value, str) else tuple(value))

    def checked(key: str, key_path: str, texts: tuple[str, ...]) -> tuple[str, ...]:
        if not texts and key_path.endswith("descriptive"):
            raise TemplateError(f"{source}: {key_path}: needs at least one answer")
        for i, text in enumerate(texts):
            _check_template(source, key_path + (f"[{i}]" if len(texts) > 1 else ""), key, text)
        return texts

    def variants(key: str, key_path: str, value: _VariantsModel | None) -> Variants:
        if value is None:  # left out of the file: the type's spec brings its templates
            spec_variants = _spec_variants(key)
            assert spec_variants is not None
            return spec_variants
        _check_template(source, f"{key_path}.terse", key, value.terse)
        paraphrases = checked(key, f"{key_path}.descriptive", as_list(value.descriptive))
        commanded = checked(key, f"{key_path}.commanded", as_list(value.commanded))
        if value.cause is not None:
            _check_cause(source, f"{key_path}.cause", key, value.cause)
        return Variants(terse=value.terse, descriptive=paraphrases[0], paraphrases=paraphrases, commanded=commanded,
                        cause=value.cause)

    def answers(key: str, value: _AnswersModel | None, default: tuple[str, ...]) -> tuple[str, ...]:
        return default if value is None else checked(key, f"{key}.descriptive", as_list(value.descriptive))

    return TemplateSet(
        name=model.name,
        description=model.description,
        source=source,
        success=variants("success", "success", model.success),
        after_failure=variants("after_failure", "after_failure", model.after_failure),
        earlier_cause=answers("earlier_cause", model.earlier_cause, _DEFAULT_EARLIER),
        observed=answers("observed", model.observed, _DEFAULT_OBSERVED),
        failures=MappingProxyType(
            {
                name: variants(name, f"failures.{name}", getattr(model.failures, name))
                for name in REGISTRY
            }
        ),
    )
