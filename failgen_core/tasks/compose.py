"""The composer: chain primitive recipes into ordinary task files.

A compose spec (YAML) lists tasks; each names its bodies (as in a task file; ``place`` may be left
out to take the recipe's or the kind's default randomisation) and its ``steps``, each a one-key
mapping ``{recipe: {params}}``. Keyframes, sub-task paraphrases, the success predicate, the
randomisation text and the scene changes a recipe needs come from the recipes; the result is a
plain task file (validated by :func:`failgen_core.tasks.schema.load_task`) that a user can edit.
The composer also proposes a failure config from the recipes' keyframe roles (grasp, carry,
place, contact), which the sweeper then measures.

Example::

    tasks:
      - name: put_red_bar_on_plate
        family: place_on
        objects:
          - {name: red_bar, shape: box, size: [0.11, 0.035, 0.035], color: red, description: red bar}
        fixtures:
          - {name: plate, kind: plate, color: white, description: plate}
        steps:
          - pick_place_on: {object: red_bar, target: plate}

Errors name the spec file and the key path (``tasks[2].steps[1].place_on.target: ...``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from failgen_core.failures.spec import REGISTRY
from failgen_core.tasks.recipes import MACROS, RECIPES, BodyInfo, RecipeError, StepPlan
from failgen_core.tasks.schema import TaskFileError, TaskSpec, load_yaml_file

# Default randomisation per fixture kind and for free objects (ranges the hand-written library uses).
FIXTURE_PLACES: dict[str, dict[str, Any]] = {
    "drawer": {"x": [0.66, 0.72], "y": [-0.12, 0.12], "yaw": [-0.15, 0.15]},
    "lidbox": {"x": [0.5, 0.56], "y": [-0.12, 0.12], "yaw": [-0.2, 0.2]},
    "button": {"x": [0.45, 0.65], "y": [-0.2, 0.2], "yaw": [-0.5, 0.5]},
    "tray": {"x": [0.5, 0.65], "y": [-0.2, 0.2], "yaw": [-0.3, 0.3]},
    "plate": {"x": [0.5, 0.65], "y": [-0.2, 0.2]},
    "marker": {"x": [0.5, 0.6], "y": [-0.2, 0.2]},
    "shelf": {"x": [0.58, 0.64], "y": [-0.15, 0.15], "yaw": [-0.2, 0.2]},
    "socket": {"x": [0.5, 0.62], "y": [-0.18, 0.18], "yaw": [-0.3, 0.3]},
    "door": {"x": [0.62, 0.68], "y": [-0.1, 0.06], "yaw": [-0.15, 0.15]},
    "knob": {"x": [0.45, 0.62], "y": [-0.18, 0.18], "yaw": [-0.4, 0.4]},
}
OBJECT_PLACE = {"x": [0.42, 0.62], "y": [-0.22, 0.22]}
TASK_KEYS = ("name", "family", "heldout", "description", "objects", "fixtures", "steps", "success",
             "min_separation_m", "order_matters", "randomisation", "success_condition")


class ComposeError(TaskFileError):
    """A compose spec that cannot be turned into tasks; the message names the file and the key path."""


@dataclass(frozen=True)
class ComposedTask:
    """A composed task: its file contents and the failure config the recipes propose."""

    name: str
    data: dict[str, Any]  # the task file's mapping (key order as written)
    failures: dict[str, Any]  # a failure config mapping {task, failures}


def _place_words(place: dict[str, Any]) -> str:
    def rng(v: Any) -> str:
        if isinstance(v, list):
            return f"{v[0]:g} to {v[1]:g}" if v[0] != v[1] else f"{v[0]:g}"
        return f"{v:g}"
    parts = [f"{k} {rng(place[k])}{' rad' if k == 'yaw' else ' m'}" for k in ("x", "y", "yaw") if k in place]
    where = f" from the {place['relative_to'].replace('_', ' ')}" if place.get("relative_to") else ""
    return ", ".join(parts) + where


def _default_object_place(obj: dict[str, Any]) -> dict[str, Any]:
    place = dict(OBJECT_PLACE)
    size = obj.get("size") or []
    if obj.get("shape") == "box" and len(size) == 3 and size[0] > 1.8 * size[1]:
        place["yaw"] = [1.3, 1.85]  # a bar lies across the approach so the fingers close on its width
    elif obj.get("shape") == "box":
        place["yaw"] = [-0.5, 0.5]
    elif obj.get("shape") == "lshape":  # like a bar: the long arm lies across the approach
        place["yaw"] = [1.3, 1.85]
    elif obj.get("shape") == "mug":  # the handle points anywhere ahead of the robot
        place["yaw"] = [-0.8, 0.8]
    return place


def _expand(step: dict[str, Any], key: str) -> list[tuple[str, str, dict[str, Any]]]:
    """(recipe, key path, params) of a step, macros expanded into primitive steps."""
    if not isinstance(step, dict) or len(step) != 1:
        raise ValueError(f"{key}: expected a mapping with exactly one recipe name, e.g. {{pick: {{object: ...}}}}")
    (name, params), = step.items()
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise ValueError(f"{key}.{name}: expected a mapping of recipe parameters")
    k = f"{key}.{name}"
    if name in RECIPES:
        return [(name, k, params)]
    if name not in MACROS:
        raise ValueError(f"{key}: unknown recipe {name!r}; known: {', '.join([*RECIPES, *MACROS])}")
    p = dict(params)
    if name == "stack":
        objs = p.pop("objects", None)
        if not isinstance(objs, list) or len(objs) < 2 or not all(isinstance(o, str) for o in objs):
            raise ValueError(f"{k}.objects: expected a list of 2 or more body names, base first")
        if p:
            raise ValueError(f"{k}.{next(iter(p))}: unknown parameter; expected objects")
        out = []
        for lower, upper in zip(objs, objs[1:], strict=False):
            out.append(("pick", f"{k}.objects", {"object": upper}))
            out.append(("place_on", f"{k}.objects", {"object": upper, "target": lower}))
        return out
    if name == "insert_peg":
        peg, socket = p.pop("peg", None), p.pop("socket", None)
        if peg is None or socket is None:
            raise ValueError(f"{k}: expected 'peg' and 'socket'")
        if p:
            raise ValueError(f"{k}.{next(iter(p))}: unknown parameter; expected peg, socket")
        return [("pick", f"{k}.peg", {"object": peg}), ("place_in", k, {"object": peg, "target": socket})]
    pick_params = {"object": p.get("object")}
    if "lift_m" in p:
        pick_params["lift_m"] = p.pop("lift_m")
    second = {"pick_place_on": "place_on", "pick_place_in": "place_in", "pick_place_beside": "place_beside"}[name]
    return [("pick", k, pick_params), (second, k, p)]


def _run_recipe(name: str, key: str, params: dict[str, Any], bodies: dict[str, BodyInfo]) -> StepPlan:
    model, fn = RECIPES[name]
    try:
        parsed = model.model_validate(params)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        raise ValueError(f"{key}.{loc}: {str(err['msg']).removeprefix('Value error, ')}") from None
    try:
        return fn(parsed, bodies)
    except RecipeError as exc:
        raise ValueError(f"{key}.{exc.param}: {exc}") from None


def _failures(name: str, keyframes: list[dict[str, Any]], plans: list[tuple[int, StepPlan]],
              objects: list[dict[str, Any]], fixtures: list[dict[str, Any]]) -> dict[str, Any]:
    """A failure config from the recipes' keyframe roles (the sweeper measures and prunes it)."""
    roles: dict[str, list[int]] = {}
    for start, plan in plans:
        for role, ks in plan.roles.items():
            roles.setdefault(role, []).extend(start + k for k in ks)
    grasp = sorted(k for k in roles.get("grasp", []) if keyframes[k].get("gripper") == "close")
    carry = sorted(roles.get("carry", []))
    place = sorted(roles.get("place", []))
    contact = sorted(roles.get("contact", []))
    approach = sorted(roles.get("approach", []))
    held = [k for k in carry if any(g < k for g in grasp)]
    reach = sorted(set(grasp + place + contact)) or list(range(len(keyframes)))
    turn = sorted(set(grasp + place + contact)) or reach
    # Where each keyframe-site type applies, in the recipes' roles (failgen_core.failures.spec.Where).
    at = {"close": grasp, "held": held, "reach": reach, "turn": turn, "after_first": [k for k in turn if k > 0]}
    pairs = sorted({(k - 1, k) for k in grasp + contact + place if k > 0} | {(k, k + 1) for k in approach
                                                                              if k + 1 < len(keyframes)})
    kinds = {o["name"]: ("object", o.get("shape")) for o in objects} | {f["name"]: ("fixture", f.get("kind"))
                                                                         for f in fixtures}
    distractors = {o["name"] for o in objects if o.get("distractor")}
    anchored = {kf["anchor"] for kf in keyframes}
    lookalikes: list[tuple[str, list[str]]] = []
    for subject in dict.fromkeys(plan.subject for _, plan in plans):
        if subject in distractors or subject not in anchored:
            continue
        cat, kind = kinds[subject]
        same = [n for n, (c, kd) in kinds.items() if n != subject and c == cat and (c == "object" or kd == kind)]
        looks = [n for n in same if n in distractors] or same
        if looks:
            lookalikes.append((subject, looks))
    entries: list[dict[str, Any]] = []
    for ftype, spec in REGISTRY.items():
        if spec.site == "pairs":
            if pairs:
                entries.append({"type": ftype, "pairs": [list(p) for p in pairs]})
        elif spec.site == "alternatives":
            entries.extend({"type": ftype, "original": subject, "alternatives": looks} for subject, looks in lookalikes)
        elif at[spec.where or "reach"]:
            entries.append({"type": ftype, "keyframes": at[spec.where or "reach"]})
    return {"task": name, "failures": entries}


def compose_task(spec: dict[str, Any], key: str) -> ComposedTask:
    """One task from its spec mapping (``key`` is its key path in the spec, for messages).

    Raises:
        ValueError: ``key.sub.key: message`` for a spec that does not compose.
    """
    if not isinstance(spec, dict):
        raise ValueError(f"{key}: expected a mapping of task fields")
    for field_name in spec:
        if field_name not in TASK_KEYS:
            raise ValueError(f"{key}.{field_name}: unknown key; expected one of {', '.join(TASK_KEYS)}")
    for required in ("name", "family", "steps"):
        if required not in spec:
            raise ValueError(f"{key}.{required}: missing required key")
    steps = spec["steps"]
    if not isinstance(steps, list) or not steps:
        raise ValueError(f"{key}.steps: expected a non-empty list of recipe steps")
    objects = [dict(o) for o in spec.get("objects") or []]
    fixtures = [dict(f) for f in spec.get("fixtures") or []]
    for group, items in (("objects", objects), ("fixtures", fixtures)):
        for j, item in enumerate(items):
            if not isinstance(item, dict) or "name" not in item:
                raise ValueError(f"{key}.{group}[{j}]: expected a body mapping with a name")
    bodies: dict[str, BodyInfo] = {}
    for o in objects:
        bodies[o["name"]] = BodyInfo(o["name"], str(o.get("shape")), tuple(o.get("size") or ()),
                                     str(o.get("description", o["name"])))
    for f in fixtures:
        bodies[f["name"]] = BodyInfo(f["name"], str(f.get("kind")), (), str(f.get("description", f["name"])),
                                     float(f.get("joint", 0.0)))
    keyframes: list[dict[str, Any]] = []
    plans: list[tuple[int, StepPlan]] = []
    for i, step in enumerate(steps):
        for recipe, rkey, params in _expand(step, f"{key}.steps[{i}]"):
            plan = _run_recipe(recipe, rkey, params, bodies)
            plans.append((len(keyframes), plan))
            keyframes.extend(plan.keyframes)
    # Scene changes the recipes need: placements, starting joints (first use), frictions.
    joints: dict[str, float] = {}
    placements: dict[str, dict[str, Any]] = {}
    overrides: dict[str, dict[str, Any]] = {}
    for _, plan in plans:
        for n, q in plan.joints.items():
            joints.setdefault(n, q)
        for n, pl in plan.placements.items():
            placements.setdefault(n, pl)
        for n, ov in plan.overrides.items():
            overrides.setdefault(n, {}).update(ov)
    for o in objects:
        for k2, v in overrides.get(o["name"], {}).items():
            o.setdefault(k2, v)
        if "place" not in o and not o.get("on"):
            o["place"] = placements.get(o["name"], _default_object_place(o))
    for f in fixtures:
        if "joint" not in f and joints.get(f["name"]):
            f["joint"] = joints[f["name"]]
        if "place" not in f:
            f["place"] = placements.get(f["name"], FIXTURE_PLACES.get(str(f.get("kind")), dict(OBJECT_PLACE)))
    # Success: the last term about each subject (a later step on the same body supersedes an earlier one).
    terms: dict[str, tuple[dict[str, Any], str]] = {}
    presses: list[str] = []
    for _, plan in plans:
        for (subject, pred), words in zip(plan.success, plan.words, strict=True):
            terms.pop(subject, None)
            terms[subject] = (pred, words)
            if "pressed" in pred:
                presses.append(pred["pressed"]["button"])
    if len(presses) > 1:
        for b in presses:
            terms.pop(b, None)
        terms["presses"] = ({"pressed_in_order": {"buttons": presses}},
                            "the buttons were first pressed in the order " + ", ".join(
                                bodies[b].description for b in presses))
    preds = [p for p, _ in terms.values()]
    success = spec.get("success") or (preds[0] if len(preds) == 1 else {"all": preds})
    words = "; ".join(w for _, w in terms.values())
    order_matters = spec.get("order_matters", any(p.order_matters for _, p in plans) or len(presses) > 1)
    movers = [o for o in objects if "place" in o and not o.get("distractor")]
    rand = "; ".join(f"{b.get('description', b['name'])} at {_place_words(b['place'])}"
                     for b in [*fixtures, *movers] if isinstance(b.get("place"), dict))
    distract = [o.get("description", o["name"]) for o in objects if o.get("distractor")]
    if distract:
        rand += "; look-alike " + ", ".join(distract) + " placed at random"
    if any(o.get("on") for o in objects):
        rand += "; " + ", ".join(f"{o.get('description')} starts on the {bodies[o['on']].description}"
                                  for o in objects if o.get("on"))
    description = spec.get("description") or _describe(keyframes, plans)
    data: dict[str, Any] = {
        "name": spec["name"], "family": spec["family"], "heldout": bool(spec.get("heldout", False)),
        "description": description,
        "randomisation": spec.get("randomisation") or rand,
        "success_condition": spec.get("success_condition") or words,
        "order_matters": bool(order_matters),
    }
    if "min_separation_m" in spec:
        data["min_separation_m"] = spec["min_separation_m"]
    data.update({"objects": objects, "fixtures": fixtures, "keyframes": keyframes, "success": success})
    failures = _failures(spec["name"], keyframes, plans, objects, fixtures)
    return ComposedTask(spec["name"], data, failures)


def _describe(keyframes: list[dict[str, Any]], plans: list[tuple[int, StepPlan]]) -> str:
    """One sentence from the steps' place/act keyframes' first paraphrases."""
    acts = []
    for start, plan in plans:
        ks = plan.roles.get("place") or plan.roles.get("contact") or plan.roles.get("grasp") or [0]
        acts.append(keyframes[start + ks[-1]]["subtask"][0])
    text = ", then ".join(dict.fromkeys(acts))
    return text[0].upper() + text[1:] + "."


def load_spec(path: str | Path) -> list[ComposedTask]:
    """Compose every task of a spec file, each validated as a task file would be.

    Raises:
        ComposeError: naming the spec file and the key path.
    """
    path = Path(path)
    data = load_yaml_file(path)
    if not isinstance(data, dict) or not isinstance(data.get("tasks"), list):
        raise ComposeError(f"{path}: tasks: expected a mapping with a 'tasks' list")
    extra = [k for k in data if k != "tasks"]
    if extra:
        raise ComposeError(f"{path}: {extra[0]}: unknown key; expected tasks")
    out: list[ComposedTask] = []
    seen: set[str] = set()
    for i, item in enumerate(data["tasks"]):
        key = f"tasks[{i}]"
        try:
            task = compose_task(item, key)
        except ValueError as exc:
            raise ComposeError(f"{path}: {exc}") from None
        if task.name in seen:
            raise ComposeError(f"{path}: {key}.name: duplicate task name {task.name!r}")
        seen.add(task.name)
        _validate(path, key, task)
        out.append(task)
    return out


def _validate(path: Path, key: str, task: ComposedTask) -> None:
    """The composed mapping must load as a task file; problems are reported at the spec's task."""
    from failgen_core.tasks.predicates import validate_predicate

    try:
        spec = TaskSpec.model_validate(task.data)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err["loc"])
            lines.append(f"{path}: {key}{loc}: {str(err['msg']).removeprefix('Value error, ')}")
        raise ComposeError("\n".join(lines)) from None
    kinds = {o.name: o.shape for o in spec.objects} | {f.name: f.kind for f in spec.fixtures}
    try:
        validate_predicate(spec.success, kinds, key=f"{key}.success")
    except ValueError as exc:
        raise ComposeError(f"{path}: {exc}") from None


class _Dumper(yaml.SafeDumper):
    pass


def _flow_list(dumper: yaml.SafeDumper, data: list[Any]) -> Any:
    flow = all(isinstance(v, int | float | str) for v in data) and not any(isinstance(v, bool) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _flow_list)


def dump_task(task: ComposedTask) -> str:
    """The task file text (stable: key order as composed, short lists inline)."""
    header = "# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)\n"
    return header + yaml.dump(task.data, Dumper=_Dumper, sort_keys=False, width=120, allow_unicode=True)


def dump_failures(task: ComposedTask) -> str:
    """The proposed failure config text."""
    header = "# proposed by `failatlas tasks compose` from the recipes' keyframe roles\n"
    return header + yaml.dump(task.failures, Dumper=_Dumper, sort_keys=False, width=120)


def write_tasks(tasks: list[ComposedTask], out: Path, *, failures_out: Path | None = None) -> list[Path]:
    """Write ``<out>/<name>.yaml`` per task (and proposed failure configs); returns the task paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for task in tasks:
        path = out / f"{task.name}.yaml"
        path.write_text(dump_task(task))
        paths.append(path)
        if failures_out is not None:
            failures_out.mkdir(parents=True, exist_ok=True)
            (failures_out / f"{task.name}.yaml").write_text(dump_failures(task))
    return paths


__all__ = ["ComposeError", "ComposedTask", "compose_task", "dump_failures", "dump_task", "load_spec", "write_tasks"]
