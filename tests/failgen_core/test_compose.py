"""Tests of the composer: golden output, a composed task run nominally, errors naming file and key,
and the composed library (its files are what its spec composes; its coverage and held-out set)."""

from __future__ import annotations

import copy
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml

from failgen_core.episode import run_episode
from failgen_core.failures.config import failure_config_for, load_failure_config
from failgen_core.failures.types import FAILURE_TYPES
from failgen_core.sim.world import World
from failgen_core.tasks.compose import ComposeError, dump_failures, dump_task, load_spec, write_tasks
from failgen_core.tasks.library import LIBRARY_DIR, all_tasks, default_heldout_tasks, get_task
from failgen_core.tasks.schema import load_task

DATA = Path(__file__).with_name("data") / "compose"
LIBRARY_SPEC = Path(__file__).resolve().parents[2] / "failgen_core" / "tasks" / "recipes" / "library_spec.yaml"
SPEC: dict[str, Any] = yaml.safe_load((DATA / "spec.yaml").read_text())


def test_composed_output_matches_the_golden_files(tmp_path: Path) -> None:
    (task,) = load_spec(DATA / "spec.yaml")
    assert dump_task(task) == (DATA / "golden_stack_and_shelve.yaml").read_text()
    assert dump_failures(task) == (DATA / "golden_stack_and_shelve.failures.yaml").read_text()
    # The written file is an ordinary task file, and its proposed failure config loads against it.
    (path,) = write_tasks([task], tmp_path, failures_out=tmp_path / "failures")
    spec = load_task(path)
    assert spec.heldout and spec.family == "golden"
    assert len(spec.keyframes) == 12
    assert spec.success == {"all": [{"on_top": {"object": "red_block", "support": "blue_block"}},
                                    {"on_top": {"object": "blue_block", "support": "shelf"}}]}
    config = load_failure_config(tmp_path / "failures" / "golden_stack_and_shelve.yaml", spec)
    assert {e.type for e in config.failures} == set(FAILURE_TYPES)


def test_a_composed_task_runs_nominally(tmp_path: Path, world: World) -> None:
    (path,) = write_tasks(load_spec(DATA / "spec.yaml"), tmp_path)
    task = get_task(str(path))
    rollout = run_episode(world, task, 0)
    rollout.release()
    assert rollout.success
    assert len(rollout.keyframes) == 12


def broken_spec_message(tmp_path: Path, change: Any, spec: dict[str, Any] | None = None) -> str:
    """The error of loading ``spec`` (default: this file's SPEC) after ``change``; it must name the file."""
    data = copy.deepcopy(SPEC if spec is None else spec)
    change(data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ComposeError) as info:
        load_spec(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    return message


@pytest.mark.parametrize(("change", "expected"), [
    (lambda d: d["tasks"][0]["steps"].append({"fly": {}}), "tasks[0].steps[2]: unknown recipe 'fly'"),
    (lambda d: d["tasks"][0]["steps"][1]["pick_place_on"].update(target="moon"),
     "tasks[0].steps[1].pick_place_on.target: unknown body 'moon'"),
    (lambda d: d["tasks"][0]["steps"][1]["pick_place_on"].update(lift_m="high"), "tasks[0].steps[1].pick_place_on.lift_m:"),
    (lambda d: d["tasks"][0]["steps"][1]["pick_place_on"].update(target="pink_block", speed=1),
     "tasks[0].steps[1].pick_place_on.speed: Extra inputs are not permitted"),
    (lambda d: d["tasks"][0]["steps"].__setitem__(0, {"stack": {"objects": ["blue_block"]}}),
     "tasks[0].steps[0].stack.objects: expected a list of 2 or more"),
    (lambda d: d["tasks"][0]["steps"].__setitem__(0, {"press": {"button": "red_block"}}),
     "tasks[0].steps[0].press.button: 'red_block' is a box; expected one of button"),
    (lambda d: d["tasks"][0].update(colour="red"), "tasks[0].colour: unknown key"),
    (lambda d: d["tasks"][0].pop("steps"), "tasks[0].steps: missing required key"),
    (lambda d: d["tasks"][0]["objects"][0].update(color="mauve"), "tasks[0].objects[0].color: unknown colour 'mauve'"),
    (lambda d: d["tasks"].append(copy.deepcopy(d["tasks"][0])), "tasks[1].name: duplicate task name"),
])
def test_a_broken_spec_names_its_file_and_key(tmp_path: Path, change: Any, expected: str) -> None:
    assert expected in broken_spec_message(tmp_path, change)


def test_the_cli_composes_and_reports_a_broken_spec(tmp_path: Path) -> None:
    from tests.failgen_core.test_tasks_cli import run_cli

    ok = run_cli("tasks", "compose", str(DATA / "spec.yaml"), "--out", str(tmp_path / "out"))
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "out" / "golden_stack_and_shelve.yaml").read_text() == (
        DATA / "golden_stack_and_shelve.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text("tasks:\n  - {name: x, family: f, steps: [{pick: {object: ghost}}]}\n")
    result = run_cli("tasks", "compose", str(bad), "--out", str(tmp_path / "out2"))
    assert result.returncode == 2
    assert f"{bad}: tasks[0].steps[0].pick.object: unknown body 'ghost'" in result.stderr
    assert not (tmp_path / "out2").exists()


# ----------------------------------------------------------------------------- the composed library
def test_library_files_are_what_the_library_spec_composes() -> None:
    for task in load_spec(LIBRARY_SPEC):
        assert (LIBRARY_DIR / f"{task.name}.yaml").read_text() == dump_task(task), task.name


def test_library_size_families_and_heldout_set() -> None:
    tasks = all_tasks()
    assert len(tasks) >= 60
    assert len({t.family for t in tasks}) >= 15
    assert sum(len(t.keyframes) >= 6 for t in tasks) >= 20
    heldout = default_heldout_tasks()
    assert len(heldout) >= 10
    train_families = {t.family for t in tasks if not t.heldout}
    assert not {t.family for t in tasks if t.heldout} & train_families  # held out by family
    kinds = Counter(f.kind for t in tasks for f in t.fixtures)
    assert kinds["shelf"] >= 3 and kinds["socket"] >= 3


def test_every_failure_type_is_kept_in_a_third_of_the_tasks() -> None:
    tasks = all_tasks()
    per_type: Counter[str] = Counter()
    for task in tasks:
        per_type.update({e.type for e in failure_config_for(task).failures})
    for failure_type in FAILURE_TYPES:
        assert per_type[failure_type] * 3 >= len(tasks), (failure_type, per_type[failure_type])


def test_new_fixtures_are_in_the_scene_record() -> None:
    from failgen_core.generation.scene_record import _fixture_links
    from failgen_core.sim import assets

    for kind in ("shelf", "socket"):
        links = _fixture_links(kind, assets.rgba("wood"))
        assert links and all(v["shape"] == "box" for link in links for v in link["visuals"])
        assert len(links[0]["visuals"]) >= 3


def test_split_default_holds_out_the_library_heldout_tasks(tmp_path: Path, capsys: Any) -> None:
    import json

    from explorer.cli import main
    from tests.annotations.curation_factory import make_dataset

    heldout = default_heldout_tasks()
    from store import Store

    ds = make_dataset(tmp_path / "ds", tasks=(heldout[0], "lift_yellow_bar"), seeds=range(3), keyframes=2)
    with Store.open(ds.root / "store.duckdb", root=ds.root) as st:
        st.ingest()
    assert main(["split", str(ds.root), "--name", "d", "--heldout-tasks", "default", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["params"]["heldout_tasks"] == [heldout[0]]  # the default set, as far as the store has it
    assert out["totals"]["test"]["episodes"] == sum(1 for e in ds.episodes if e.task == heldout[0])


def test_tasks_list_json_has_family_and_heldout() -> None:
    import json

    from tests.failgen_core.test_tasks_cli import run_cli

    result = run_cli("tasks", "list", "--json")
    assert result.returncode == 0, result.stderr
    rows = {r["name"]: r for r in json.loads(result.stdout)}
    assert rows["insert_blue_peg"]["family"] == "peg_insert" and rows["insert_blue_peg"]["heldout"] is True
    assert rows["pick_and_lift"]["heldout"] is False
    assert sorted(n for n, r in rows.items() if r["heldout"]) == sorted(default_heldout_tasks())
