"""Tests of the task files: the packaged library's coverage, and load errors of broken YAML files.

Broken files are written to ``tmp_path`` from a small valid task; each error must be a
:class:`TaskFileError` whose message names the file and the key path of the problem.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from failgen_core.episode import build_scene, resolve_target
from failgen_core.sim.world import World
from failgen_core.tasks.library import LIBRARY_DIR, all_tasks, get_task, select_tasks, task_paths
from failgen_core.tasks.predicates import bodies_in
from failgen_core.tasks.schema import TaskFileError, TaskSpec, load_task, task_hash

VALID: dict[str, Any] = {
    "name": "tiny",
    "family": "place",
    "description": "Put the red bar on the plate.",
    "randomisation": "bar x 0.45-0.6 m, y -0.1-0.1 m; a blue look-alike bar.",
    "success_condition": "the red bar rests on the plate and the blue bar was not lifted.",
    "order_matters": True,
    "objects": [
        {"name": "red_bar", "shape": "box", "size": [0.09, 0.035, 0.035], "color": "red", "description": "red bar",
         "place": {"x": [0.45, 0.6], "y": [-0.1, 0.1]}},
        {"name": "blue_bar", "shape": "box", "size": [0.09, 0.035, 0.035], "color": "blue",
         "description": "blue bar", "distractor": True, "place": {"x": 0.5, "y": -0.25}},
    ],
    "fixtures": [{"name": "plate", "kind": "plate", "color": "white", "description": "plate",
                  "place": {"x": 0.5, "y": 0.25}}],
    "keyframes": [
        {"anchor": "red_bar", "offset": [0, 0, 0.1], "gripper": "open", "subtask": ["move above the red bar"]},
        {"anchor": "red_bar", "gripper": "close", "subtask": ["grasp the red bar", "pick up the red bar"]},
        {"anchor": "plate", "point": "top", "offset": [0, 0, 0.03], "gripper": "open",
         "subtask": ["put the red bar on the plate"]},
    ],
    "success": {"all": [{"on_top": {"object": "red_bar", "support": "plate"}},
                        {"not": {"lifted": {"object": "blue_bar"}}}]},
}


def write_task(tmp_path: Path, data: Any, stem: str = "tiny") -> Path:
    """Write ``data`` as YAML to ``tmp_path/<stem>.yaml``."""
    path = tmp_path / f"{stem}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def mutated(change: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    """A deep copy of VALID changed by ``change``."""
    data = copy.deepcopy(VALID)
    change(data)
    return data


# ----------------------------------------------------------------------------- the packaged library
def test_every_library_task_loads_and_is_named_after_its_file() -> None:
    paths = task_paths()
    assert len(paths) >= 16
    for name, path in paths.items():
        task = load_task(path)
        assert task.name == name == path.stem
        assert get_task(name) == task


def test_library_coverage() -> None:
    tasks = all_tasks()
    assert len(tasks) >= 16
    assert sum(len(t.keyframes) >= 5 for t in tasks) >= 8
    assert sum(any(o.distractor for o in t.objects) for t in tasks) >= 6
    assert sum(t.order_matters for t in tasks) >= 6
    assert len({t.family for t in tasks}) >= 5


@pytest.mark.parametrize("name", sorted(task_paths()))
def test_library_task_is_well_formed(name: str) -> None:
    task = get_task(name)
    for field in (task.description, task.randomisation, task.success_condition):
        assert field.strip()
    for k, kf in enumerate(task.keyframes):
        assert 1 <= len(kf.subtask) <= 3, (name, k)
        assert len(set(kf.subtask)) == len(kf.subtask), (name, k)  # paraphrases, not copies
        assert all(s.strip() for s in kf.subtask)
    distractors = {o.name for o in task.objects if o.distractor}
    # A look-alike is never what the nominal demo handles or what success requires.
    assert not distractors & {kf.anchor for kf in task.keyframes}, name
    assert not distractors & set(bodies_in(task.success)) - _negated_bodies(task.success), name


def _negated_bodies(expr: dict[str, Any]) -> set[str]:
    (op, args), = expr.items()
    if op == "not":
        return set(bodies_in(args))
    if op in ("all", "any"):
        return set().union(*(_negated_bodies(sub) for sub in args))
    return set()


def test_every_library_scene_builds_and_its_keyframes_resolve(world: World) -> None:
    """Seed 0 of every task places its bodies and each keyframe target resolves within the arm's reach."""
    for task in all_tasks():
        scene = build_scene(world, task, 0)
        assert set(task.body_names) <= set(scene), task.name
        for kf in task.keyframes:
            target = resolve_target(world, kf, kf.anchor)
            assert np.all(np.isfinite(target.pos)), (task.name, kf.subtask[0])
            assert np.linalg.norm(target.pos[:2]) < 0.85, (task.name, kf.subtask[0])
            assert np.linalg.norm(target.quat) == pytest.approx(1.0)


def test_get_task_by_path_and_by_name(tmp_path: Path) -> None:
    path = write_task(tmp_path, VALID)
    task = get_task(str(path))
    assert isinstance(task, TaskSpec)
    assert task.name == "tiny"
    assert task.body_names == ["red_bar", "blue_bar", "plate"]
    assert task.description_of("plate") == "plate"
    assert [t.name for t in select_tasks("pick_and_lift, push_button")] == ["pick_and_lift", "push_button"]
    assert len(select_tasks("all")) == len(task_paths()) == len(select_tasks(None))
    with pytest.raises(TaskFileError, match="unknown task 'no_such_task'; known: .*pick_and_lift"):
        get_task("no_such_task")


def test_task_hash_is_the_file_content_hash(tmp_path: Path) -> None:
    path = write_task(tmp_path, VALID)
    first = task_hash(path)
    assert first == task_hash(path) and len(first) == 64
    path.write_text(path.read_text() + "\n# a comment\n")
    assert task_hash(path) != first
    assert task_hash(LIBRARY_DIR / "pick_and_lift.yaml") != first


# ----------------------------------------------------------------------------- broken files
def test_the_valid_tiny_task_loads(tmp_path: Path) -> None:
    task = load_task(write_task(tmp_path, VALID))
    assert [len(k.subtask) for k in task.keyframes] == [1, 2, 1]
    assert task.objects[0].place.x.low == 0.45 and task.objects[1].place.x.high == 0.5


def test_invalid_yaml_syntax_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "tiny.yaml"
    path.write_text("name: tiny\nfamily: place\ndescription: a: b\nkeyframes: []\n")
    with pytest.raises(TaskFileError) as info:
        load_task(path)
    message = str(info.value)
    assert str(path) in message
    assert "line 3" in message
    assert "invalid YAML" in message


def test_a_file_that_is_not_a_mapping(tmp_path: Path) -> None:
    path = tmp_path / "tiny.yaml"
    path.write_text("- just\n- a list\n")
    with pytest.raises(TaskFileError, match="<root>: expected a mapping"):
        load_task(path)


def test_a_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TaskFileError, match="cannot read"):
        load_task(tmp_path / "absent.yaml")


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], None]:
    """A change that sets the dotted/indexed ``path`` (e.g. ``keyframes.1.anchor``) to ``value``."""

    def change(data: dict[str, Any]) -> None:
        *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
        node: Any = data
        for part in parents:
            node = node[part]
        node[last] = value

    return change


BROKEN: list[tuple[str, Callable[[dict[str, Any]], None], str]] = [
    ("unknown top-level key", _set("colour", "red"), "colour"),
    ("unknown object key", _set("objects.0.colour", "red"), "objects[0].colour"),
    ("unknown keyframe key", _set("keyframes.2.grip", "open"), "keyframes[2].grip"),
    ("missing required key", lambda d: d.pop("success_condition"), "success_condition"),
    ("wrong type: number", _set("min_separation_m", "far"), "min_separation_m"),
    ("wrong type: list", _set("keyframes.0.offset", "up"), "keyframes[0].offset"),
    ("wrong length: offset", _set("keyframes.0.offset", [0, 0]), "keyframes[0].offset"),
    ("wrong literal: gripper", _set("keyframes.1.gripper", "squeeze"), "keyframes[1].gripper"),
    ("wrong literal: shape", _set("objects.0.shape", "torus"), "objects[0].shape"),
    ("wrong literal: fixture kind", _set("fixtures.0.kind", "teapot"), "fixtures[0].kind"),
    ("reversed range", _set("objects.0.place.x", [0.6, 0.4]), "objects[0].place.x"),
    ("size count", _set("objects.0.size", [0.1, 0.1]), "objects[0]"),
    ("no paraphrase", _set("keyframes.1.subtask", []), "keyframes[1].subtask"),
    ("four paraphrases", _set("keyframes.1.subtask", ["a", "b", "c", "d"]), "keyframes[1].subtask"),
    ("empty paraphrase", _set("keyframes.1.subtask", ["grasp", " "]), "keyframes[1].subtask"),
    ("unknown anchor body", _set("keyframes.1.anchor", "ghost"), "keyframes[1].anchor"),
    ("unknown support body", _set("objects.1.on", "ghost"), "objects[1].on"),
    ("duplicate body name", _set("fixtures.0.name", "red_bar"), "duplicate body names"),
    ("unknown predicate", _set("success", {"levitating": {"object": "red_bar"}}), "success: unknown predicate"),
    ("unknown nested predicate", _set("success.all.1", {"hovering": {}}), "success.all[1]"),
    ("bad predicate argument", _set("success.all.0.on_top.suport", "plate"), "success.all[0].on_top.suport"),
    ("missing predicate argument", _set("success.all.0", {"on_top": {"object": "red_bar"}}),
     "success.all[0].on_top.support"),
    ("predicate on unknown body", _set("success.all.1.not", {"lifted": {"object": "green_bar"}}),
     "success.all[1].not.lifted.object"),
    ("name is not the file stem", _set("name", "other"), "name: expected the file stem"),
]


@pytest.mark.parametrize(("change", "key_path"), [(c, k) for _, c, k in BROKEN], ids=[b[0] for b in BROKEN])
def test_broken_task_error_names_file_and_key(tmp_path: Path, change: Callable[[dict[str, Any]], None],
                                              key_path: str) -> None:
    path = write_task(tmp_path, mutated(change))
    with pytest.raises(TaskFileError) as info:
        load_task(path)
    message = str(info.value)
    assert str(path) in message
    assert key_path in message, message


# ----------------------------------------------------------------------------- closed validation gaps
# Files that once loaded without error and failed only when an episode ran (found while writing these
# tests). load_task now refuses each of them with the file and key path; these tests keep it so.
GAPS: list[tuple[str, Callable[[dict[str, Any]], None], str]] = [
    # validate_predicate checks argument names, not their values: evaluate raises a numpy UFuncTypeError.
    ("predicate argument of the wrong type", _set("success.all.1.not.lifted.height_m", "ten cm"),
     "success.all[1].not.lifted.height_m"),
    # TaskSpec._references checks objects' place.relative_to / on, not fixtures': build_scene raises KeyError.
    ("fixture placed relative to an unknown body", _set("fixtures.0.place.relative_to", "ghost"), "fixtures[0]"),
    # Colour names are checked by assets.rgba at build time (ValueError), not at load.
    ("unknown colour name", _set("objects.0.color", "chartreuse"), "objects[0].color"),
    # Named points are resolved at run time (episode._fixture_local_point): ValueError mid-episode.
    ("point the anchor does not have", _set("keyframes.0.point", "handle"), "keyframes[0].point"),
]


@pytest.mark.parametrize(("change", "key_path"), [(c, k) for _, c, k in GAPS], ids=[g[0] for g in GAPS])
def test_load_rejects_what_would_fail_at_run_time(tmp_path: Path, change: Callable[[dict[str, Any]], None],
                                                  key_path: str) -> None:
    path = write_task(tmp_path, mutated(change))
    with pytest.raises(TaskFileError) as info:
        load_task(path)
    assert str(path) in str(info.value) and key_path in str(info.value)


def test_files_with_those_problems_never_reach_an_episode(tmp_path: Path, world: World) -> None:
    """They are refused at load (TaskFileError), not mid-episode by a KeyError or a numpy error."""
    from failgen_core.episode import run_episode

    for label, change, _ in GAPS:
        path = write_task(tmp_path, mutated(change))
        try:
            task = load_task(path)
        except TaskFileError:
            continue
        rollout = run_episode(world, task, 0)  # reached only when the loader lets the file through
        rollout.release()
        pytest.fail(f"{label}: the file loaded and an episode ran")
    assert math.isfinite(world.ee_pose()[0][0])


def test_loader_colour_names_match_the_asset_colours() -> None:
    """The loader keeps its own list (to validate without importing pybullet); it must agree."""
    from failgen_core.sim.assets import COLORS
    from failgen_core.tasks.schema import COLOR_NAMES

    assert set(COLOR_NAMES) == set(COLORS)
