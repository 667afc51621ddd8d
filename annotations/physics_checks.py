"""Physics rules of ``failatlas check``: labels and perturbations that the recorded state contradicts.

The rules re-measure every episode from its shard's Parquet files (keyframes, steps, object poses)
with the same outcome rules the generator uses (:mod:`failgen_core.outcomes`), so a curator sees
which labels the physics contradicts, also on datasets written by older generators:

* ``physics_label_contradiction``: the current label of a sub-task differs from the label its
  measured outcome gives (sub-tasks at or after the first measured failure are "no");
* ``physics_target_below_table``: a commanded keyframe target lies below the table top;
* ``physics_slip_nothing_held``: an injected release let go of nothing, or of an object still on
  its support;
* ``physics_wrong_object_held``: a wrong-object injection re-anchored onto the body already in the
  hand;

(the types each held-body rule applies to name it in their spec: ``held_body_rule``)
* ``physics_unexplained_motion``: a perturbed keyframe ended far from both its commanded and its
  expected pose with nothing touching the robot;

Where a rule cannot be computed on an episode's recording (the held body and contacts were not
recorded before generator 0.2; a task recipe is missing), it is not a finding: the report's
``not_computable`` says, per rule, on how many episodes and why.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq

from failgen_core.dataset.vocabulary import FAILURE_SPECS
from failgen_core.failures.spec import RegistryView
from store.protocols import StoreLike

RULES: dict[str, str] = {
    "physics_label_contradiction": "the label contradicts the sub-task's outcome measured from the recorded state",
    "physics_target_below_table": "a commanded keyframe target lies below the table top",
    "physics_slip_nothing_held": "an injected release let go of nothing, or of an object still resting on its support",
    "physics_wrong_object_held": "a wrong-object injection re-anchored onto the body already in the hand",
    "physics_unexplained_motion": "a perturbed keyframe ended far from any intended pose with nothing in contact",
    "physics_angle_claim": "a stated rotation differs from the twist about the named axis at the keyframe it describes",
    "physics_cause_not_named": "a failure answer describes a perturbation at an earlier sub-task without naming it",
    "physics_unmeasured_clause": "a clause the recording contradicts (a close never commanded, an unmeasured "
                                 "'although', 'off its support' of a fixture, 'approaching')",
    "physics_offset_claim": "a stated offset or distance the recording contradicts (under 1 cm or not the largest "
                            "axis; a drawer distance not measured to its moving part)",
}
# Which rule of ``failatlas check`` each claim kind of :func:`answer_claims` reports under.
CLAIM_RULES: dict[str, str] = {
    "stated_angle": "physics_angle_claim", "asked_subtask": "physics_cause_not_named",
    "close_commanded": "physics_unmeasured_clause", "although_clause": "physics_unmeasured_clause",
    "fixture_support": "physics_unmeasured_clause", "translation_head": "physics_offset_claim",
    "drawer_distance": "physics_offset_claim",
}
TABLE_TOP_Z_M = 0.0
# The held-body rule of each failure type whose spec names one (a view: follows later registrations);
# the type's injection class says which of its discard reasons the held body gives.
_HELD_BODY_RULES: Mapping[str, str] = RegistryView(lambda: {name: spec.held_body_rule for name, spec in
                                                            FAILURE_SPECS.items() if spec.held_body_rule})
_EPISODES_SQL = """
    SELECT e.episode_id, e.task, e.shard_id, e.failure_type, e.failure_keyframe, e.params
    FROM episode e ORDER BY e.shard_id, e.episode_id
"""
def _labels_sql() -> str:
    """Every included QA pair's effective label (the one rule of store.effective)."""
    from store.effective import effective_sql

    e = effective_sql("q")
    return (f"SELECT q.qa_id, q.episode_id, q.subtask, {e.label} AS label, {e.explanation} AS explanation "
            f"FROM qa q WHERE {e.included}")


def _task_specs(root: Path) -> dict[str, Any]:
    """The task recipes copied into the dataset (``tasks/<task>.yaml``), by name."""
    from failgen_core.tasks.schema import load_task

    out: dict[str, Any] = {}
    for path in sorted((root / "tasks").glob("*.yaml")):
        try:
            out[path.stem] = load_task(path)
        except Exception:  # noqa: BLE001 - a broken recipe makes its episodes not computable, nothing else
            continue
    return out


def _column(table: Any, name: str) -> list[Any] | None:
    return table.column(name).to_pylist() if name in table.column_names else None


def _shard_recordings(folder: Path, tasks: dict[str, Any], episodes: list[tuple[Any, ...]]) -> dict[str, Any]:
    """Recordings of the listed episodes of one shard (episode id -> Recording or a reason string)."""
    from failgen_core.outcomes import Recording

    wanted = {e[0] for e in episodes}
    try:
        keyframes = pq.read_table(folder / "keyframes.parquet").to_pylist()
        steps = pq.read_table(folder / "steps.parquet")
        objects = pq.read_table(folder / "objects.parquet")
        scenes = {r["episode_id"]: r for r in pq.read_table(folder / "episodes.parquet").to_pylist()}
    except Exception as exc:  # noqa: BLE001 - unreadable shard files: every episode is not computable
        return {eid: f"shard files unreadable ({type(exc).__name__})" for eid in wanted}
    out: dict[str, Any] = {}
    step_ids = np.array(steps.column("episode_id").to_pylist())
    obj_ids = np.array(objects.column("episode_id").to_pylist())
    held_col = _column(steps, "held")
    cols = {n: _column(steps, n) for n in ("finger_contacts", "arm_contacts", "held_contacts")}
    step_arr = steps.column("step").to_numpy()
    q = np.array(steps.column("q").to_pylist(), dtype=np.float32).reshape(-1, 9) if steps.num_rows else np.zeros((0, 9))
    ee = (np.array(steps.column("ee_pos").to_pylist(), dtype=np.float32).reshape(-1, 3)
          if "ee_pos" in steps.column_names and steps.num_rows else None)
    o_names = np.array(objects.column("object").to_pylist())
    o_step = objects.column("step").to_numpy()
    o_pos = np.array(objects.column("pos").to_pylist(), dtype=np.float32).reshape(-1, 3)
    o_quat = np.array(objects.column("quat").to_pylist(), dtype=np.float32).reshape(-1, 4)
    o_joint = objects.column("joint").to_numpy(zero_copy_only=False).astype(np.float32)
    for eid, task_name, *_ in episodes:
        task = tasks.get(task_name)
        if task is None:
            out[eid] = f"task recipe tasks/{task_name}.yaml missing or invalid"
            continue
        sel = np.nonzero(step_ids == eid)[0]
        osel = np.nonzero(obj_ids == eid)[0]
        kfs = sorted((r for r in keyframes if r["episode_id"] == eid), key=lambda r: r["k"])
        if not len(sel) or not kfs:
            out[eid] = "no steps or keyframes recorded"
            continue
        for kf in kfs:
            if "expected_pos" not in kf:  # older datasets: the nominal target is the expected one unless swapped
                kf["expected_pos"], kf["expected_quat"] = kf["nominal_pos"], kf["nominal_quat"]
                kf["expected_unknown"] = kf["source_k"] != kf["k"]
        objs: dict[str, Any] = {}
        names = o_names[osel]
        for name in dict.fromkeys(names.tolist()):
            m = osel[names == name]
            objs[name] = (o_step[m], o_pos[m], o_quat[m], o_joint[m])
        row = scenes.get(eid, {})
        try:
            scene = json.loads(row.get("scene") or "{}")
        except ValueError:
            scene = {}
        lo, hi = int(sel[0]), int(sel[-1]) + 1  # an episode's steps are contiguous in its shard

        def cut(col: list[Any] | None, lo: int = lo, hi: int = hi) -> list[Any] | None:
            return None if col is None else col[lo:hi]

        out[eid] = Recording(
            task=task, keyframes=kfs, step=step_arr[lo:hi], q=q[lo:hi], held=cut(held_col),
            finger_contacts=cut(cols["finger_contacts"]), arm_contacts=cut(cols["arm_contacts"]),
            held_contacts=cut(cols["held_contacts"]), objects=objs,
            press_steps={k: int(v) for k, v in (scene.get("press_steps") or {}).items()},
            slip_step=row.get("slip_step"), ee_pos=None if ee is None else ee[lo:hi],
        )
    return out


# The gripper's stated turn: its templates put a direction after the angle ("pitched 53 degrees
# clockwise") or say "off by N degrees". Other angles of an answer are measured outcomes ("the peg lay
# across the socket, tilted 90 degrees from its axis") and are not the turn.
_DEGREES = re.compile(r"\b(\d+) degrees? (?:clockwise|counter-clockwise)\b|\boff by (\d+) degrees?\b")
# A translation answer that states the commanded offset, not the realised one (the templates'
# "commanded" answers: "the gripper's target was shifted", "the robot aimed", "the gripper was sent").
_COMMANDED = re.compile(r"\btarget was (?:shifted|moved)\b|\baimed\b|\bwas sent\b")
_FROM_CENTRE = re.compile(r"ended (\d+(?:\.\d+)?) (cm|mm) from the centre of the ([a-z ]+?), not")


def _subtask_texts(task: Any, k: int) -> list[str]:
    return [t.strip().rstrip(".").lower() for t in task.keyframes[k].subtask]


@dataclass(frozen=True)
class Claim:
    """One claim of one answer, recomputed from the recording."""

    kind: str  # a key of CLAIM_RULES without the "physics_" prefix
    qa_id: str
    contradicted: bool
    message: str


def answer_claims(rec: Any, outcome: Any, ep: Mapping[str, Any], qas: list[Mapping[str, Any]]) -> list[Claim]:
    """The checkable claims of an episode's "no" answers, each recomputed from its recording.

    Args:
        rec: The episode's Recording.
        outcome: ``measure(rec)``.
        ep: The episode row (failure_type, failure_keyframe, failed_subtask, params).
        qas: Its QA rows (qa_id, subtask, label, explanation).
    """
    from failgen_core.outcomes import RecordedScene, body_geometry
    from failgen_core.outcomes.explain import _reference_point
    from failgen_core.rotations import twist_between

    task = rec.task
    out: list[Claim] = []

    def claim(kind: str, qa: Mapping[str, Any], contradicted: bool, message: str) -> None:
        out.append(Claim(kind, qa["qa_id"], bool(contradicted), message))

    ftype, injected = ep["failure_type"], ep["failure_keyframe"]
    fixtures = {f.name for f in task.fixtures}
    geometry = body_geometry(task)
    for qa in qas:
        k, text = int(qa["subtask"]), qa["explanation"]
        if qa["label"] != "no":
            continue
        own = ftype != "none" and k == ep["failed_subtask"]
        kf = rec.keyframes[k]
        if "closed without holding" in text or "gripper closed" in text:
            claim("close_commanded", qa, kf.get("gripper_action") != "close",
                  f"says the gripper closed at sub-task {k}, where the command was '{kf.get('gripper_action')}'")
        if "although an earlier sub-task had achieved it" in text:
            check = outcome.subtasks[k].first_failure() if k < len(outcome.subtasks) else None
            achieved = check is not None and any(c.ok and c.rule == "term:" + check.rule.split(":", 1)[1]
                                                 for s in outcome.subtasks[:k] for c in s.checks)
            claim("although_clause", qa, not achieved, "says an earlier sub-task had achieved the condition; "
                  "no earlier sub-task's check measured it true")
        if "off its support" in text or "approaching the" in text:
            params = json.loads(ep["params"] or "{}")
            claim("fixture_support", qa, "approaching the" in text or params.get("object") in fixtures,
                  "says 'off its support' of a fixture, or 'approaching' at a sub-task that is not an approach")
        match = _FROM_CENTRE.search(text)
        if match:
            name = next((f.name for f in task.fixtures if f.description == match.group(3) and f.kind == "drawer"), None)
            if name is not None:
                stated = float(match.group(1)) / (100 if match.group(2) == "cm" else 1000)
                end = rec.final_step if k == len(rec.keyframes) - 1 else int(kf["end_step"])
                scene = RecordedScene(rec, geometry, end)
                obj = next((o.name for o in task.objects if o.description in text), None)
                if obj is not None:
                    pos = scene.body_pose(obj)[0]
                    ref = _reference_point(scene, name)
                    true = math.hypot(pos[0] - ref[0], pos[1] - ref[1])
                    claim("drawer_distance", qa, abs(true - stated) > 0.011,
                          f"states {stated * 100:.1f} cm from the drawer; its moving part is {true * 100:.1f} cm away")
        if not own or injected is None:
            continue
        injected = int(injected)
        if injected < k:
            named = any(t in text.lower() for t in _subtask_texts(task, injected))
            claim("asked_subtask", qa, not named, f"the perturbation acted at sub-task {injected}, "
                  f"before the asked sub-task {k}, and the answer does not name it")
        described = injected if injected <= k else k
        if ftype.startswith("rotation_"):
            stated = _DEGREES.search(text)
            if stated:
                degrees = int(stated.group(1) or stated.group(2))
                d = rec.keyframes[described]
                twist = math.degrees(twist_between(np.array(d["reached_quat"]), np.array(d["expected_quat"]), ftype[-1]))
                claim("stated_angle", qa, abs(abs(twist) - degrees) > 1.5,
                      f"states {degrees} degrees; the twist about {ftype[-1]} at sub-task {described} "
                      f"is {abs(twist):.0f}")
        if ftype.startswith("translation_") and injected == k:
            d = rec.keyframes[k]
            offset = np.array(d["reached_pos"]) - np.array(d["expected_pos"])
            axis = "xyz".index(ftype[-1])
            shown = abs(offset[axis]) >= 0.01 and abs(offset[axis]) >= np.max(np.abs(offset))
            realised_head = not _COMMANDED.search(text)
            claim("translation_head", qa, realised_head and not shown,
                  f"blames the realised offset {np.round(offset * 100, 1).tolist()} cm, under 1 cm or not the "
                  "largest along its axis")


    return out


def physics_findings(store: StoreLike, cur: Any, selected: Iterable[str]) -> tuple[list[Any], dict[str, str]]:
    """Findings of the selected physics rules over every episode of the store's dataset.

    Returns:
        The findings, and per selected rule that could not be computed on some episodes, a line
        saying on how many and why.
    """
    from annotations.checks import Finding
    from failgen_core.outcomes import held_body_reason, invalid_reason, measure
    from failgen_core.qa.labels import label_for

    selected = set(selected) & set(RULES)
    if not selected:
        return [], {}
    skipped: dict[str, dict[str, int]] = {}

    def cannot(rule: str, why: str) -> None:
        if rule in selected:
            skipped.setdefault(rule, {}).setdefault(why, 0)
            skipped[rule][why] += 1

    root = Path(store.root)
    tasks = _task_specs(root)
    episodes = cur.execute(_EPISODES_SQL).fetchall()
    qa_by_episode: dict[str, list[tuple[str, int, str]]] = {}
    texts: dict[str, str] = {}
    for qa_id, eid, subtask, label, explanation in cur.execute(_labels_sql()).fetchall():
        qa_by_episode.setdefault(eid, []).append((qa_id, int(subtask), label))
        texts[qa_id] = explanation or ""
    failed_by_episode = dict(cur.execute("SELECT episode_id, failed_subtask FROM episode").fetchall())
    claim_rules = {kind for kind, rule in CLAIM_RULES.items() if rule in selected}
    by_shard: dict[str, list[tuple[Any, ...]]] = {}
    for e in episodes:
        by_shard.setdefault(e[2], []).append(e[:2] + e[3:])
    out: list[Any] = []
    for shard_id, eps in by_shard.items():
        recordings = _shard_recordings(root / "shards" / shard_id, tasks, eps)
        for eid, _task, failure_type, _keyframe, params_text in eps:
            qas = sorted(qa_by_episode.get(eid, []), key=lambda t: t[1])
            if not qas:
                continue
            rec = recordings.get(eid)
            first_qa = qas[0][0]
            if isinstance(rec, str) or rec is None:
                for rule in RULES:
                    cannot(rule, str(rec))
                continue
            outcome = measure(rec)
            if outcome.uncomputable:
                cannot("physics_label_contradiction", "computed without the held-body rules (held body not recorded)")
            if any(kf.get("expected_unknown") for kf in rec.keyframes):
                cannot("physics_label_contradiction", "reach of swapped keyframes compared with the swapped target "
                       "(expected pose not recorded)")
            held_rule = _HELD_BODY_RULES.get(failure_type)
            if rec.held is None and held_rule:
                cannot(held_rule, "held body not recorded")
            if rec.finger_contacts is None and failure_type != "none":
                cannot("physics_unexplained_motion", "contacts not recorded")
            if "physics_label_contradiction" in selected:
                measured = outcome.failed_subtask
                # A sub-task with an uncomputable rule (and no failing one) has an unknown outcome:
                # labels from there on are only compared when a known failure came earlier.
                unknown = next((s.k for s in outcome.subtasks if s.ok and any(c.ok is None for c in s.checks)), None)
                for qa_id, k, label in qas:
                    if unknown is not None and k >= unknown and (measured is None or measured > unknown):
                        continue
                    want = label_for(k, measured)
                    if label != want:
                        why = (f"measured: sub-task {measured} failed ({outcome.failure_message})" if measured is not None
                               else "measured: every sub-task succeeded")
                        out.append(Finding("physics_label_contradiction", qa_id,
                                           f"label '{label}' on sub-task {k}, but the recorded state says '{want}'; {why}"))
            if claim_rules:
                row = {"failure_type": failure_type, "failure_keyframe": _keyframe, "params": params_text,
                       "failed_subtask": failed_by_episode.get(eid)}
                rows = [{"qa_id": q, "subtask": k, "label": label, "explanation": texts.get(q, "")}
                        for q, k, label in qas]
                for c in answer_claims(rec, outcome, row, rows):
                    if c.contradicted and c.kind in claim_rules:
                        out.append(Finding(CLAIM_RULES[c.kind], c.qa_id, c.message))
            if "physics_target_below_table" in selected:
                for kf in rec.keyframes:
                    z = float(kf["target_pos"][2])
                    if z < TABLE_TOP_Z_M:
                        qa = next((q for q in qas if q[1] == kf["k"]), qas[0])
                        out.append(Finding("physics_target_below_table", qa[0],
                                           f"keyframe {kf['k']} commanded {abs(z) * 100:.1f} cm below the table top"))
            if held_rule and rec.held is not None:
                try:
                    params = json.loads(params_text or "{}")
                except ValueError:
                    params = {}
                reason = held_body_reason(rec, failure_type, params)
                rule = held_rule if reason is not None else None
                if rule in selected:
                    out.append(Finding(rule, first_qa, f"{failure_type}: {reason}"))
            if "physics_unexplained_motion" in selected and failure_type != "none" and rec.finger_contacts is not None:
                if invalid_reason(rec, "none", {}, -1) == "unexplained_motion":
                    out.append(Finding("physics_unexplained_motion", first_qa,
                                       "a perturbed keyframe ended > 8 cm from its commanded and expected poses, "
                                       "touching nothing"))
    lines = {rule: "; ".join(f"{n} episodes: {why}" for why, n in sorted(reasons.items()))
             for rule, reasons in sorted(skipped.items())}
    return out, lines


__all__ = ["RULES", "physics_findings"]
