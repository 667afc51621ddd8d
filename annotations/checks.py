"""Consistency checks: curated labels that contradict the generator's own metadata.

Rules (each finding has a rule id, the QA id and a message):

* ``explanation_type_mismatch``: the explanation names a failure type other than the episode's
  and does not name the episode's own (a keyword map per type, :data:`TYPE_PATTERNS`; only clear
  phrases count, so an explanation is flagged only when it plainly describes another failure).
* ``yes_after_failure``: label "yes" on a sub-task at or after the episode's failed sub-task.
* ``no_before_failure``: label "no" on a sub-task before the failed sub-task of a failure episode.
* ``no_on_nominal``: label "no" on a nominal episode.
* ``answer_label_mismatch``: the answer text starts with "yes" while the label is "no", or the
  other way round (trainers learn the text, metrics read the label).
* ``grid_missing`` / ``grid_unreadable``: the grid image is absent, escapes the dataset root, is
  not a readable image, or differs from the file its writer recorded (``qa.grid_sha256``; see
  :mod:`store.integrity`).

Rejected pairs are not checked (exports leave them out). Each run gets a new ``check_run`` number
and its findings are stored in the ``finding`` table, so the UI can filter on the latest run.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import duckdb
import pyarrow as pa

from annotations import physics_checks
from annotations._files import PathResolver, parallel_map
from failgen_core.dataset.vocabulary import TYPE_PATTERNS, UNKNOWN, answer_word, named_failure_types  # noqa: F401 (re-exported)
from failgen_core.errors import FailAtlasError
from store.effective import effective_sql
from store.integrity import IMAGE_CHECK_MODES, check_image
from store.protocols import StoreLike

RULES: dict[str, str] = {
    "explanation_type_mismatch": "the explanation names another failure type than the episode's",
    "yes_after_failure": "a 'yes' at or after the failed sub-task",
    "no_before_failure": "a 'no' before the failed sub-task",
    "no_on_nominal": "a 'no' on a nominal episode",
    "answer_label_mismatch": "the answer text starts with the opposite of the label",
    "grid_missing": "the grid image is missing",
    "grid_unreadable": "the grid image cannot be read",
}
IMAGE_MODES = IMAGE_CHECK_MODES
RULES.update(physics_checks.RULES)  # re-measured from the recorded state (annotations/physics_checks.py)


class CheckError(FailAtlasError, ValueError):
    """A check run that cannot start (unknown rule or image mode)."""


@dataclass(frozen=True)
class Finding:
    """One flagged QA pair."""

    rule: str  # a key of RULES
    qa_id: str
    message: str


@dataclass(frozen=True)
class CheckReport:
    """The result of one check run."""

    check_run: int  # run number stored with the findings
    checked: int  # QA pairs checked (rejected ones are not)
    findings: tuple[Finding, ...]  # sorted by rule then qa_id
    not_computable: dict[str, str] = field(default_factory=dict)  # physics rule -> on how many episodes and why

    def counts(self) -> dict[str, int]:
        """Findings per rule, every rule present."""
        out = dict.fromkeys(RULES, 0)
        for f in self.findings:
            out[f.rule] += 1
        return out

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (``failatlas check --json``)."""
        return {
            "check_run": self.check_run,
            "checked": self.checked,
            "counts": self.counts(),
            "findings": [f.__dict__ for f in self.findings],
            "not_computable": dict(self.not_computable),
        }


def type_mismatch(explanation: str, episode_type: str, subtask_texts: Sequence[str] = ()) -> str | None:
    """The message of an ``explanation_type_mismatch`` finding, or None when consistent.

    Outside the sub-task clauses (and outside any of ``subtask_texts``, the tasks' paraphrases, which
    answers quote: "failed to swing the lid open and let go"), the text must name another type and
    not the episode's own.
    """
    if subtask_texts:
        lowered = explanation.lower()
        for text in subtask_texts:  # longest first, so a paraphrase inside another is not half-masked
            lowered = lowered.replace(text.lower(), " ")
        explanation = lowered
    named = named_failure_types(explanation, mask_subtasks=True)
    if not named or episode_type in named or episode_type == UNKNOWN:  # imported data may not know its type
        return None
    names = ", ".join(sorted(named))
    if episode_type == "none":
        return f"explanation names failure type {names} but the episode is nominal"
    return f"explanation names failure type {names} but the episode's failure type is {episode_type}"


def image_problem(path: Path, mode: str = "quick", *, sha256: str | None = None) -> tuple[str, str] | None:
    """(rule, message) when a grid image is missing, unreadable or not the file its writer recorded, else None.

    The rule is :func:`store.integrity.check_image`'s (the checksum when one was recorded, else
    the PNG signature and trailer); ``full`` also decodes the image, ``skip`` checks nothing.
    """
    problem = check_image(path, mode, sha256=sha256)
    return None if problem is None else (problem.rule, problem.message)


_EFF = effective_sql("q")
_BASE = f"""
    FROM qa q
    JOIN episode e ON e.episode_id = q.episode_id
    WHERE {_EFF.included}
"""

_LABEL_RULES_SQL = f"""
    WITH t AS (
      SELECT q.qa_id, {_EFF.label} AS label, q.subtask, e.failed_subtask, e.failure_type AS ep_type
      {_BASE}
    )
    SELECT 'yes_after_failure', qa_id,
           'label is ''yes'' on sub-task ' || subtask || ', at or after the failed sub-task ' || failed_subtask
    FROM t WHERE label = 'yes' AND failed_subtask IS NOT NULL AND subtask >= failed_subtask
    UNION ALL
    SELECT 'no_before_failure', qa_id,
           'label is ''no'' on sub-task ' || subtask || ', before the failed sub-task ' || failed_subtask
    FROM t WHERE label = 'no' AND failed_subtask IS NOT NULL AND subtask < failed_subtask
    UNION ALL
    SELECT 'no_on_nominal', qa_id, 'label is ''no'' on sub-task ' || subtask || ' of a nominal episode'
    FROM t WHERE label = 'no' AND ep_type = 'none' AND failed_subtask IS NULL
"""


def _label_findings(cur: duckdb.DuckDBPyConnection) -> list[Finding]:
    rows = cur.execute(_LABEL_RULES_SQL).fetchall()
    return [Finding(r, q, m) for r, q, m in rows]


def dataset_paraphrases(root: Path) -> list[str]:
    """Every sub-task paraphrase of the task recipes copied into ``root/tasks/`` (longest first)."""
    import yaml

    texts: set[str] = set()
    for path in sorted((root / "tasks").glob("*.yaml")):
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError):
            continue  # a broken recipe only weakens the masking; the other checks still run
        for kf in data.get("keyframes", []) or []:
            texts.update(t for t in (kf.get("subtask") or []) if isinstance(t, str) and t.strip())
    return sorted(texts, key=len, reverse=True)


def _text_findings(cur: duckdb.DuckDBPyConnection, paraphrases: Sequence[str] = ()) -> list[Finding]:
    """Explanation and answer-word rules, evaluated once per distinct (text, label, type)."""
    combos = cur.execute(
        f"""SELECT DISTINCT {_EFF.explanation}, {_EFF.label}, e.failure_type
            {_BASE}"""
    ).fetchall()
    flagged: dict[str, list[str]] = {"expl": [], "label": [], "type": [], "rule": [], "message": []}
    for expl, label, ep_type in combos:
        problems = []
        msg = type_mismatch(expl or "", ep_type, paraphrases)
        if msg:
            problems.append(("explanation_type_mismatch", msg))
        word = answer_word(expl or "")
        if word and word != label:
            problems.append(("answer_label_mismatch", f"answer text starts with '{word}' but the label is '{label}'"))
        for rule, message in problems:
            for key, value in zip(("expl", "label", "type", "rule", "message"),
                                  (expl, label, ep_type, rule, message), strict=True):
                flagged[key].append(value)
    if not flagged["rule"]:
        return []
    cur.register("_flagged_text", pa.table(flagged))
    try:
        rows = cur.execute(
            f"""SELECT f.rule, q.qa_id, f.message
                {_BASE.replace('WHERE', f'JOIN _flagged_text f ON f.expl = {_EFF.explanation} '
                               f'AND f.label = {_EFF.label} AND f.type = e.failure_type WHERE')}"""
        ).fetchall()
    finally:
        cur.unregister("_flagged_text")
    return [Finding(r, q, m) for r, q, m in rows]


def _image_findings(store: StoreLike, cur: duckdb.DuckDBPyConnection, mode: str, workers: int) -> list[Finding]:
    rows = cur.execute(f"SELECT q.qa_id, q.grid_path, q.grid_sha256 {_BASE}").fetchall()
    by_path: dict[str, list[str]] = {}
    sums: dict[str, str] = {}
    for qa_id, rel, sha in rows:
        by_path.setdefault(rel or "", []).append(qa_id)
        if sha:
            sums[rel or ""] = sha

    resolve = PathResolver(store.root)

    def check(rel: str) -> tuple[str, str] | None:
        try:
            path = resolve(rel)
        except ValueError as exc:  # PathEscapeError is a ValueError
            return ("grid_unreadable", f"grid path refused: {exc}")
        return image_problem(Path(path), mode, sha256=sums.get(rel))

    paths = sorted(by_path)
    results = parallel_map(check, paths, workers=max(1, workers))
    out = []
    for rel, problem in zip(paths, results, strict=True):
        if problem is not None:
            rule, message = problem
            out.extend(Finding(rule, qa_id, f"{message}: {rel}") for qa_id in by_path[rel])
    return out


def run_checks(store: StoreLike, *, rules: Iterable[str] | None = None, images: str = "quick", workers: int = 8,
               save: bool = True, now: datetime | None = None) -> CheckReport:
    """Run the consistency rules over every non-rejected QA pair and store the findings.

    Args:
        store: An open :class:`store.Store`.
        rules: Rule ids to run (default: all of :data:`RULES`).
        images: How grid images are checked: ``quick``, ``full`` or ``skip`` (see :func:`image_problem`).
        workers: Threads checking image files.
        save: Store the findings as a new check run.
        now: Time stored with the findings.

    Returns:
        The run number, the number of pairs checked and the findings (sorted by rule, then QA id).

    Raises:
        CheckError: An unknown rule id or image mode.
    """
    selected = set(RULES if rules is None else rules)
    unknown = selected - set(RULES)
    if unknown:
        raise CheckError(f"unknown rule(s) {', '.join(sorted(unknown))}; known: {', '.join(RULES)}")
    if images not in IMAGE_MODES:
        raise CheckError(f"unknown image check mode {images!r}; expected one of {', '.join(IMAGE_MODES)}")
    found: list[Finding] = []
    with store.cursor() as cur:
        checked = int(cur.execute(f"SELECT count(*) {_BASE}").fetchall()[0][0])
        if selected & {"yes_after_failure", "no_before_failure", "no_on_nominal"}:
            found += _label_findings(cur)
        if selected & {"explanation_type_mismatch", "answer_label_mismatch"}:
            found += _text_findings(cur, dataset_paraphrases(store.root))
        if selected & {"grid_missing", "grid_unreadable"} and images != "skip":
            found += _image_findings(store, cur, images, workers)
        physics, not_computable = physics_checks.physics_findings(store, cur, selected)
        found += physics
    findings = tuple(sorted((f for f in found if f.rule in selected), key=lambda f: (f.rule, f.qa_id, f.message)))
    run = save_findings(store, findings, now=now) if save else 0
    return CheckReport(check_run=run, checked=checked, findings=findings, not_computable=not_computable)


def save_findings(store: StoreLike, findings: Sequence[Finding], *, now: datetime | None = None) -> int:
    """Store findings as a new check run; returns its number (1, 2, ...)."""
    created_at = (now or datetime.now(UTC)).replace(tzinfo=None)
    with store.transaction() as cur:
        run = int(cur.execute("SELECT coalesce(max(check_run), 0) + 1 FROM finding").fetchall()[0][0])
        if findings:
            table = pa.table({
                "check_run": pa.array([run] * len(findings), pa.int64()),
                "rule": [f.rule for f in findings],
                "qa_id": [f.qa_id for f in findings],
                "message": [f.message for f in findings],
                "created_at": pa.array([created_at] * len(findings), pa.timestamp("us")),
            })
            cur.register("_new_findings", table)
            try:
                cur.execute("INSERT INTO finding (check_run, rule, qa_id, message, created_at) "
                            "SELECT check_run, rule, qa_id, message, created_at FROM _new_findings")
            finally:
                cur.unregister("_new_findings")
        else:
            # A run without findings still needs its number recorded, or the previous run's
            # findings would read as the latest: a marker row (rule '_run', no QA id).
            cur.execute("INSERT INTO finding VALUES (?, '_run', NULL, 'no findings', ?)", [run, created_at])
    return run


def latest_findings(store: StoreLike, *, rule: str | None = None, qa_id: str | None = None) -> list[Finding]:
    """Findings of the latest check run, optionally of one rule or one QA pair."""
    sql = ("SELECT rule, qa_id, message FROM finding WHERE check_run = (SELECT max(check_run) FROM finding) "
           "AND qa_id IS NOT NULL")
    params: list[Any] = []
    if rule is not None:
        sql += " AND rule = ?"
        params.append(rule)
    if qa_id is not None:
        sql += " AND qa_id = ?"
        params.append(qa_id)
    with store.cursor() as cur:
        rows = cur.execute(sql + " ORDER BY rule, qa_id, message", params).fetchall()
    return [Finding(r, q, m) for r, q, m in rows]
