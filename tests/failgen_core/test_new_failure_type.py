"""A failure type added from a module of its own: it generates, checks, evaluates and exports.

The type ("early_close": the gripper closes above the object, so it lifts nothing) lives in a
module written into ``tmp_path`` and imported from there; it registers its spec (mode, range,
phrases, placeholders, templates) and its injection class through the public registration API.
No project file is edited: the failure-config schema, the template files, the vocabulary tables,
the curation checks, answer parsing, the metrics and the exports read the registry.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import pyarrow.parquet as pq
import pytest

NEW = "early_close"

_MODULE = textwrap.dedent('''
    """A plug-in failure type: the gripper closes ``close_height_m`` above the close keyframe's target."""

    from __future__ import annotations

    import dataclasses
    from typing import Any

    import numpy as np

    from failgen_core.failures.spec import FailureTypeSpec, RangeParam, format_distance, register_spec
    from failgen_core.failures.types import BaseInjection, FailureType, register

    NAME = "early_close"


    def _values(spec: FailureTypeSpec, tools: Any) -> dict[str, str]:
        return {"height": format_distance(float(tools.param("height_m")))}


    SPEC = register_spec(FailureTypeSpec(
        name=NAME, mode="no_grasp", priority=5, where="close",
        summary="closes the gripper close_height_m above keyframe k's target",
        patterns=(r"closed (?:its fingers )?too early", r"closed on (?:thin )?air"),
        ranges=(RangeParam("close_height_m", (0.06, 0.09), unit="m"),),
        placeholders=("height",), fill=_values, neutral={"height": "some distance"}, object_from_params=True,
        templates={
            "terse": "No, the gripper closed too early, above the {object}.",
            "descriptive": "No, the gripper closed its fingers too early, {height} above the {object}: "
                           "{outcome}, so it failed to {subtask_text}.",
        },
        label=lambda k, params: f"closes {float(params['height_m']) * 100:.0f} cm high" if "height_m" in params else "",
    ))


    @dataclasses.dataclass
    class EarlyCloseInjection(BaseInjection):
        """Keyframe k's target (where the gripper closes) is raised by ``height_m``."""

        def modify_target(self, k: int, target: Any, previous: Any) -> Any:
            if k != self.keyframe:
                return target
            pos = np.array(target.pos, dtype=float)
            pos[2] += float(self.params["height_m"])
            return dataclasses.replace(target, pos=pos)


    class _EarlyClose(EarlyCloseInjection, FailureType):
        @classmethod
        def sample(cls, variant: Any, task: Any, rng: np.random.Generator, anchor: str | None) -> dict[str, Any]:
            lo, hi = variant.entry.close_height_m
            return {"height_m": round(float(rng.uniform(lo, hi)), 5), "object": anchor}


    register(NAME, _EarlyClose)
''')


@pytest.fixture
def plugin(tmp_path: Path) -> Iterator[ModuleType]:
    """The new type's module, imported from ``tmp_path``; unregistered afterwards."""
    from failgen_core.dataset.vocabulary import FAILURE_TYPES
    from failgen_core.failures.types import FAILURE_CLASSES, unregister

    path = tmp_path / "plugin_early_close.py"
    path.write_text(_MODULE, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("plugin_early_close", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(spec.name, None)
        if NEW in FAILURE_CLASSES or NEW in FAILURE_TYPES:
            unregister(NEW)
    assert NEW not in FAILURE_TYPES and len(FAILURE_TYPES) == 11


def test_a_type_registered_later_is_in_every_derived_table(plugin: ModuleType, tmp_path: Path) -> None:
    from annotations.text import clean_failure_type
    from failgen_core.dataset.vocabulary import FAILURE_MODES, FAILURE_TYPES, TYPE_PRIORITY, failure_mode_of
    from failgen_core.failures.config import FailureEntry, load_failure_config
    from failgen_core.qa.templates import PLACEHOLDERS, load_templates, neutral_values
    from failgen_core.tasks.library import get_task

    assert FAILURE_TYPES[-1] == NEW and len(FAILURE_TYPES) == 12
    assert FAILURE_MODES[NEW] == failure_mode_of(NEW) == "no_grasp"
    assert TYPE_PRIORITY.index(NEW) < TYPE_PRIORITY.index("translation_z")
    assert "close_height_m" in FailureEntry.model_fields
    assert PLACEHOLDERS[NEW] >= {"height", "object", "outcome", "subtask_text"}
    assert neutral_values(NEW)["height"] == "some distance"
    assert clean_failure_type(" Early_Close ") == NEW
    # The packaged template files do not list the type: its spec's sentences are used.
    assert load_templates(None).template(NEW, "terse") == "No, the gripper closed too early, above the {object}."
    # A config may name it with its own range, and a bad range is refused like any other.
    config = tmp_path / "pick_and_lift.yaml"
    config.write_text("task: pick_and_lift\nfailures:\n- {type: early_close, keyframes: [1], close_height_m: [0.2, 0.1]}\n")
    with pytest.raises(ValueError, match="close_height_m: expected 0 <= low <= high"):
        load_failure_config(config, get_task("pick_and_lift"))


def test_a_new_type_generates_checks_evaluates_and_exports(plugin: ModuleType, tmp_path: Path) -> None:
    from annotations.checks import run_checks
    from annotations.exports import ExportOptions, export
    from annotations.splits import create_split
    from evaluation.answers import answer_parser, dataset_templates
    from evaluation.items import load_items
    from evaluation.metrics import score_items
    from evaluation.parsing import parse_failure_type
    from failgen_core.generation import GenerationOptions, run_generation
    from store import Store

    failures = tmp_path / "failures"
    failures.mkdir()
    (failures / "pick_and_lift.yaml").write_text(
        "task: pick_and_lift\nfailures:\n- type: early_close\n  keyframes: [1]\n  close_height_m: [0.06, 0.08]\n",
        encoding="utf-8")
    root = tmp_path / "ds"
    summary = run_generation(GenerationOptions(root=root, tasks=("pick_and_lift",), seeds=1, types=(NEW,),
                                               cameras=("front",), image_size=32, failures_dir=str(failures)))
    # (a) generation: the rollout really fails, at the perturbed keyframe, and is kept.
    assert summary.errored == 0 and summary.kept_by_type.get(NEW) == 1, summary
    qa = pq.read_table(next(root.glob("shards/*/qa.parquet"))).to_pylist()
    mine = [r for r in qa if r["failure_type"] == NEW]
    assert mine and {r["failure_mode"] for r in mine} == {"no_grasp"}
    failed = next(r for r in mine if r["subtask"] == 1)
    assert failed["label"] == "no"
    assert failed["explanation"].startswith("No, the gripper closed its fingers too early, ")
    assert " cm above the red bar: " in failed["explanation"]
    assert failed["terse_explanation"] == "No, the gripper closed too early, above the red bar."
    assert json.loads(next(root.glob("shards/*/shard.json")).read_text())["kept_by_type"][NEW] == 1

    with Store.open(root / "store.duckdb", root=root) as store:
        assert store.ingest().ok
        # (b) the curation checks read the new phrases: no answer of the type is a mismatch.
        report = run_checks(store, images="skip")
        mismatches = [f for f in report.findings if f.rule == "explanation_type_mismatch"]
        assert mismatches == [] and report.findings == (), report.findings

        # (c) evaluation parses the generated answers to the type and counts it in failure-type accuracy.
        assert parse_failure_type(failed["explanation"]) == NEW
        assert parse_failure_type(failed["terse_explanation"]) == NEW
        parser = answer_parser(dataset_templates(root))
        items = load_items(store)
        decisive = [it for it in items if it.failure_type == NEW and it.names_failure]
        assert [it.target_class for it in decisive] == [NEW]
        truth = {it.qa_id: {"text": it.explanation} for it in items}
        scores = score_items(items, truth, cosine=False, parser=parser).scores["failure_type_acc"]
        assert scores[decisive[0].qa_id] == 1.0
        wrong = {**truth, decisive[0].qa_id: {"text": "No, the gripper never closed on the red bar."}}
        assert score_items(items, wrong, cosine=False, parser=parser).scores["failure_type_acc"][decisive[0].qa_id] == 0.0

        # (d) an export carries the type's rows, with their mode.
        create_split(store, "main", val_percent=0)
        result = export(store, ExportOptions(format="parquet", split="main", images="none"), tmp_path / "export")
        rows = pq.read_table(tmp_path / "export" / "train.parquet").to_pylist()
        assert {r["qa_id"] for r in rows if r["failure_type"] == NEW} == {r["qa_id"] for r in mine}
        assert {r["failure_mode"] for r in rows if r["failure_type"] == NEW} == {"no_grasp"}
        assert result.manifest["counts"]["per_failure_type"]["train"][NEW] == len(mine)
