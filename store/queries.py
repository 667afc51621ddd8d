"""Query building for the QA browser: filters, keyset pages, facets, stats.

Every query here reads the *effective* values of a QA pair, as defined once in
:mod:`store.effective`: a QA with a current label shows its label / failure type / explanation
(rejected ones included), any other QA shows the generator's and is ``unreviewed``. The current
label is stored in the pair's own ``qa`` row, so no query here joins another table for it.

Pages are keyset-paged on ``qa_id`` (``qa_id > after ORDER BY qa_id``); the ``qa`` table is kept
physically clustered by ``qa_id`` (see :func:`store.ingest.recluster_qa`), so that a page only
reads the row groups it needs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import duckdb

from store.effective import REVIEW_STATUSES, UNREVIEWED, effective_sql
from store.errors import FilterError

_EFF = effective_sql("q")
EFF_LABEL = _EFF.label
EFF_FAILURE_TYPE = _EFF.failure_type
EFF_FAILURE_MODE = _EFF.failure_mode
EFF_EXPLANATION = _EFF.explanation
REVIEW_STATUS = _EFF.review_status

# The columns of a QA row as returned by pages, qa() and episode_detail() (from ``qa q`` alone).
ROW_COLUMNS = f"""q.qa_id, q.episode_id, q.task, q.seed, q.subtask, q.question,
  {EFF_LABEL} AS label, {EFF_FAILURE_TYPE} AS failure_type, {EFF_EXPLANATION} AS explanation,
  q.terse_explanation, {EFF_FAILURE_MODE} AS failure_mode, q.failure_keyframe, q.grid_path, q.grid_sha256, q.camera_order,
  q.shard_id, q.label AS original_label, q.failure_type AS original_failure_type,
  q.explanation AS original_explanation, q.failure_mode AS original_failure_mode,
  {REVIEW_STATUS} AS review_status, {_EFF.revision} AS label_revision, {_EFF.updated_by} AS updated_by,
  {_EFF.updated_at} AS updated_at"""
# The columns of a results-list row (``fields="summary"``): what a list or gallery of pairs shows.
# Every column a statement returns costs planning and a column scan, so a browser's page asks for
# these and reads one pair's full row (``Store.qa``) when it is opened.
SUMMARY_COLUMNS = f"""q.qa_id, q.episode_id, q.task, q.seed, q.subtask,
  {EFF_LABEL} AS label, {EFF_FAILURE_TYPE} AS failure_type, {EFF_FAILURE_MODE} AS failure_mode,
  q.failure_keyframe, q.grid_path, {REVIEW_STATUS} AS review_status, {_EFF.revision} AS label_revision"""
PAGE_FIELDS: dict[str, str] = {"full": ROW_COLUMNS, "summary": SUMMARY_COLUMNS}

Choice = str | tuple[str, ...] | None


@dataclass(frozen=True)
class QAFilter:
    """A filter over QA pairs; every field left ``None`` matches everything.

    Fields marked "one or several" take a string or a sequence of strings (matched with IN).
    """

    task: Choice = None  # task name(s), one or several
    failure_type: Choice = None  # effective failure type(s) ("none" for nominal), one or several
    failure_mode: Choice = None  # effective failure mode(s) (of the effective type), one or several
    keyframe: int | None = None  # the episode's failure keyframe
    subtask: int | None = None  # sub-task index k
    label: Choice = None  # effective label(s): "yes" / "no"
    split: str | None = None  # split name; its latest version unless split_version is given
    split_part: Choice = None  # "train" / "val" / "test", one or several; needs split
    split_version: int | None = None  # a specific version of the split
    review_status: Choice = None  # unreviewed / accepted / corrected / rejected, one or several
    prediction_run: str | None = None  # only QAs with a prediction in this run
    correct: bool | None = None  # that prediction was (in)correct; needs prediction_run
    text: str | None = None  # case-insensitive substring of the effective explanation
    finding_rule: str | None = None  # QAs flagged by this rule in the latest check run
    episode_id: str | None = None  # QAs of one episode

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, Sequence) and not isinstance(value, str):
                object.__setattr__(self, f.name, tuple(value))
        if self.correct is not None and self.prediction_run is None:
            raise FilterError("QAFilter.correct needs prediction_run")
        if (self.split_part is not None or self.split_version is not None) and self.split is None:
            raise FilterError("QAFilter.split_part / split_version need split")
        statuses = (self.review_status,) if isinstance(self.review_status, str) else self.review_status or ()
        unknown = [s for s in statuses if s not in REVIEW_STATUSES]
        if unknown:
            raise FilterError(f"unknown review status {unknown}; expected one of {list(REVIEW_STATUSES)}")

    def replace(self, **changes: Any) -> QAFilter:
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class Page:
    """One keyset page of QA rows."""

    rows: list[dict[str, Any]]  # QA rows (PAGE_FIELDS columns, plus split_part / prediction_* when filtered)
    next_after: str | None  # pass as ``after_qa_id`` for the next page; None on the last page


# The effective value expressions of a QA pair (store.effective), by filter field.
EFFECTIVE = {"label": EFF_LABEL, "failure_type": EFF_FAILURE_TYPE, "failure_mode": EFF_FAILURE_MODE,
             "explanation": EFF_EXPLANATION, "review_status": REVIEW_STATUS}


@dataclass
class SqlParts:
    """Joins and conditions of a filtered QA query over ``qa q``."""

    joins: list[str] = field(default_factory=list)
    join_params: list[Any] = field(default_factory=list)
    where: list[str] = field(default_factory=list)
    where_params: list[Any] = field(default_factory=list)
    split: tuple[str, int | None] | None = None  # (name, version) joined by the filter
    prediction_run: str | None = None  # run joined by the filter

    @property
    def params(self) -> list[Any]:
        """Parameters in placeholder order of ``{from_sql} {where_sql}``."""
        return [*self.join_params, *self.where_params]

    @property
    def joins_sql(self) -> str:
        """The filter's joins (split assignment, prediction)."""
        return " ".join(self.joins)

    @property
    def from_sql(self) -> str:
        """``FROM qa q ...`` with the filter's joins."""
        return " ".join(["FROM qa q", *self.joins])

    @property
    def condition(self) -> str:
        """All conditions joined with AND (``true`` when none)."""
        return " AND ".join(f"({c})" for c in self.where) if self.where else "true"

    @property
    def where_sql(self) -> str:
        """``WHERE ...``."""
        return f"WHERE {self.condition}"


def _choice(parts: SqlParts, expr: str, value: Choice) -> None:
    if value is None:
        return
    values = (value,) if isinstance(value, str) else value
    if len(values) == 1:
        parts.where.append(f"{expr} = ?")
    else:
        parts.where.append(f"{expr} IN ({', '.join('?' for _ in values)})")
    parts.where_params.extend(values)


def _condition(parts: SqlParts, sql: str, *params: Any) -> None:
    parts.where.append(sql)
    parts.where_params.extend(params)


def escape_like(text: str) -> str:
    r"""Escape ``\``, ``%`` and ``_`` for ``ILIKE ... ESCAPE '\'``."""
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


def latest_split_version(cur: duckdb.DuckDBPyConnection, name: str) -> int | None:
    """The latest version of split ``name`` (from ``split`` or ``split_assignment``), None if unknown."""
    # fetchall, not fetchone: an unfinished result would block the cursor's next statement.
    row = cur.execute("SELECT max(version) FROM split WHERE name = ?", [name]).fetchall()[0]
    if row[0] is None:  # assignments written without their split row
        row = cur.execute("SELECT max(version) FROM split_assignment WHERE name = ?", [name]).fetchall()[0]
    return None if row[0] is None else int(row[0])


def build_filter(cur: duckdb.DuckDBPyConnection, flt: QAFilter) -> SqlParts:
    """Translate a :class:`QAFilter` into joins, conditions and parameters (on effective values).

    Args:
        cur: a cursor (to look up a split's latest version).
        flt: the filter.
    """
    values = EFFECTIVE
    parts = SqlParts()
    if flt.split is not None:
        version = flt.split_version if flt.split_version is not None else latest_split_version(cur, flt.split)
        parts.joins.append(
            "JOIN split_assignment sa ON sa.episode_id = q.episode_id AND sa.name = ? AND sa.version = ?"
        )
        parts.join_params.extend([flt.split, version])
        parts.split = (flt.split, version)
    if flt.prediction_run is not None:
        parts.joins.append("JOIN prediction p ON p.qa_id = q.qa_id AND p.run_id = ?")
        parts.join_params.append(flt.prediction_run)
        parts.prediction_run = flt.prediction_run
    _choice(parts, "q.task", flt.task)
    _choice(parts, values["failure_type"], flt.failure_type)
    _choice(parts, values["failure_mode"], flt.failure_mode)
    if flt.keyframe is not None:
        _condition(parts, "q.failure_keyframe = ?", flt.keyframe)
    if flt.subtask is not None:
        _condition(parts, "q.subtask = ?", flt.subtask)
    _choice(parts, values["label"], flt.label)
    if flt.split is not None:
        _choice(parts, "sa.part", flt.split_part)
    _choice(parts, values["review_status"], flt.review_status)
    if flt.correct is not None:
        _condition(parts, "p.correct = ?", flt.correct)
    if flt.text:
        escaped = escape_like(flt.text)
        # ESCAPE only when needed: DuckDB matches a plain ILIKE pattern about 10% faster.
        _condition(parts, f"{values['explanation']} ILIKE ?" + (" ESCAPE '\\'" if escaped != flt.text else ""),
                   f"%{escaped}%")
    if flt.finding_rule is not None:
        _condition(
            parts,
            "q.qa_id IN (SELECT qa_id FROM finding WHERE rule = ? AND check_run = (SELECT max(check_run) FROM finding))",
            flt.finding_rule,
        )
    if flt.episode_id is not None:
        _condition(parts, "q.episode_id = ?", flt.episode_id)
    return parts


def fetch_dicts(cur: duckdb.DuckDBPyConnection, sql: str, params: Sequence[Any] = ()) -> list[dict[str, Any]]:
    """Run ``sql`` and fetch every row as a dict keyed by column name."""
    cur.execute(sql, list(params))
    names = [d[0] for d in cur.description or []]
    return [dict(zip(names, row, strict=True)) for row in cur.fetchall()]


# Keyset pages scan the qa_id range after the cursor in windows: the first holds about
# FIRST_WINDOW_ROWS rows, each next one WINDOW_GROWTH times more, the last is unbounded. As qa is
# clustered by qa_id, a window reads only its own row groups, and every join (current labels,
# splits, predictions) only sees the window's rows. Ids are hex hashes, so a window's share of
# the key space is its share of the rows; correctness does not depend on that (windows tile the
# key range after the cursor in string order), only speed does.
FIRST_WINDOW_ROWS = 4_096
WINDOW_GROWTH = 8
_KEY_CHARS = 12
_KEY_SPACE = 16**_KEY_CHARS
_HEX = frozenset("0123456789abcdef")


def _key(qa_id: str | None) -> int | None:
    """The position of an id in the hex key space, or None when it is not lowercase hex."""
    if qa_id is None:
        return 0
    prefix = qa_id[:_KEY_CHARS]
    if not prefix or not set(prefix) <= _HEX:
        return None
    return int(prefix.ljust(_KEY_CHARS, "0"), 16)


def _windows(after_qa_id: str | None, total_rows: int) -> list[tuple[str | None, str | None]]:
    """(exclusive lower, exclusive upper) qa_id bounds tiling everything after the cursor."""
    start = _key(after_qa_id)
    if start is None or total_rows <= FIRST_WINDOW_ROWS:
        return [(after_qa_id, None)]
    span = max(1, _KEY_SPACE * FIRST_WINDOW_ROWS // total_rows)
    bounds: list[tuple[str | None, str | None]] = []
    lower: str | None = after_qa_id
    position = start
    while True:
        position += span
        if position >= _KEY_SPACE:
            bounds.append((lower, None))
            return bounds
        upper = format(position, f"0{_KEY_CHARS}x")
        bounds.append((lower, upper))
        lower, span = upper, span * WINDOW_GROWTH


def page(cur: duckdb.DuckDBPyConnection, flt: QAFilter, *, after_qa_id: str | None, limit: int,
         total_rows: int | None = None, fields: str = "full") -> Page:
    """One page of QA rows matching ``flt`` with ``qa_id > after_qa_id``, ordered by qa_id.

    One statement on ``qa`` per key window (a first page usually needs one): the current label
    is in the same rows, so the window's matches come with their full rows and no join (a split
    or prediction filter joins its own table).

    Args:
        cur: a store cursor.
        flt: the filter.
        after_qa_id: the previous page's ``next_after`` (None for the first page).
        limit: rows per page.
        total_rows: the number of rows of ``qa`` (sizes the windows; counted when None).
        fields: ``"full"`` (:data:`ROW_COLUMNS`) or ``"summary"`` (:data:`SUMMARY_COLUMNS`).
    """
    if limit < 1:
        raise FilterError(f"limit must be >= 1, got {limit}")
    if fields not in PAGE_FIELDS:
        raise FilterError(f"fields must be one of {', '.join(PAGE_FIELDS)}, got {fields!r}")
    parts = build_filter(cur, flt)
    # The joined split part and prediction come along with the ids: no second look-up.
    extra = [
        *([("sa.part", "_split_part")] if parts.split is not None else []),
        *([("p.text", "_p_text"), ("p.label", "_p_label"), ("p.correct", "_p_correct")]
          if parts.prediction_run is not None else []),
    ]
    out_cols = ", ".join([PAGE_FIELDS[fields], *(f"{expr} AS {alias}" for expr, alias in extra)])
    if total_rows is None:
        total_rows = int(cur.execute("SELECT count(*) FROM qa").fetchall()[0][0])
    found: list[dict[str, Any]] = []
    for i, (lower, upper) in enumerate(_windows(after_qa_id, total_rows)):
        where, params = [f"({c})" for c in parts.where], list(parts.params)
        if lower is not None:
            # The first window starts after the cursor; the next ones at the previous upper bound.
            where.append("q.qa_id > ?" if i == 0 else "q.qa_id >= ?")
            params.append(lower)
        if upper is not None:
            where.append("q.qa_id < ?")
            params.append(upper)
        sql = f"SELECT {out_cols} {parts.from_sql} WHERE {' AND '.join(where) or 'true'} ORDER BY q.qa_id LIMIT ?"
        found += fetch_dicts(cur, sql, [*params, limit + 1 - len(found)])
        if len(found) > limit:
            break
    more = len(found) > limit
    rows = found[:limit]
    for row in rows:
        if parts.split is not None:
            name, version = parts.split
            row.update(split=name, split_version=version, split_part=row.pop("_split_part"))
        if parts.prediction_run is not None:
            row.update(prediction_run=parts.prediction_run, prediction_text=row.pop("_p_text"),
                       prediction_label=row.pop("_p_label"), prediction_correct=row.pop("_p_correct"))
    return Page(rows=rows, next_after=rows[-1]["qa_id"] if more else None)


FACET_DIMENSIONS = ("task", "failure_type", "failure_mode", "keyframe", "label", "review_status")


def facets(cur: duckdb.DuckDBPyConnection, flt: QAFilter) -> dict[str, Any]:
    """Counts of the QA pairs matching ``flt`` per value of each dimension.

    One scan of ``qa`` computing the effective values; with no condition at all, two (the pairs
    never touched, whose values are plain generator columns, and the others), which is about a
    fifth cheaper over every row and dearer under a condition.

    Returns:
        ``{"total": n, "task": {..}, "failure_type": {..}, "failure_mode": {..}, "keyframe": {..},
        "label": {..}, "review_status": {..}, "split": {name: {part: n}}, "correct": {..}}``.
        ``split`` is filled only when the filter names a split (its parts under the filter);
        ``correct`` (``{"correct", "incorrect", "unscored"}``) only when it names a prediction run.
        A filter matching nothing gives ``total`` 0 and empty counts.
    """
    parts = build_filter(cur, flt)
    cols = {
        "task": "q.task",
        "failure_type": EFF_FAILURE_TYPE,
        "failure_mode": EFF_FAILURE_MODE,
        "keyframe": "q.failure_keyframe",
        "label": EFF_LABEL,
        "review_status": REVIEW_STATUS,
        **({"split_part": "sa.part"} if flt.split is not None else {}),
        **({"correct": "p.correct"} if flt.prediction_run is not None else {}),
    }
    # Each grouping set is one more aggregation over every matching row: only the ones asked for.
    grouped = list(cols)
    select = ", ".join(f"{expr} AS {name}" for name, expr in cols.items())
    params = parts.params
    rows_sql = f"SELECT {select} {parts.from_sql} {parts.where_sql}"
    if not parts.where:
        generator = {**cols, "failure_type": "q.failure_type", "failure_mode": "q.failure_mode", "label": "q.label",
                     "review_status": f"'{UNREVIEWED}'"}
        rows_sql = (f"SELECT {', '.join(f'{expr} AS {name}' for name, expr in generator.items())} {parts.from_sql} "
                    f"WHERE {_EFF.untouched} UNION ALL SELECT {select} {parts.from_sql} WHERE NOT {_EFF.untouched}")
        params = [*parts.params, *parts.params]
    sql = f"""
WITH m AS ({rows_sql})
SELECT {", ".join(f"GROUPING({d}) = 0" for d in grouped)}, {", ".join(grouped)}, count(*) AS n
FROM m GROUP BY GROUPING SETS ({", ".join(f"({d})" for d in grouped)}, ())"""
    cur.execute(sql, params)
    out: dict[str, Any] = {d: {} for d in FACET_DIMENSIONS}
    out.update(total=0, split={}, correct={})
    ndim = len(grouped)
    for row in cur.fetchall():
        flags, values, n = row[:ndim], row[ndim : 2 * ndim], int(row[-1] or 0)
        if True not in flags:
            out["total"] = n
            continue
        i = flags.index(True)
        if grouped[i] == "split_part":
            out["split"].setdefault(flt.split, {})[values[i]] = n
        elif grouped[i] == "correct":
            out["correct"][{True: "correct", False: "incorrect", None: "unscored"}[values[i]]] = n
        else:
            out[grouped[i]][values[i]] = n
    return out


# The filter fields a browser offers as one choice each, and what choosing another value drops.
OPTION_DIMENSIONS: dict[str, dict[str, Any]] = {
    "task": {"task": None},
    "failure_type": {"failure_type": None},
    "review_status": {"review_status": None},
    "split": {"split": None, "split_part": None, "split_version": None},
    "finding_rule": {"finding_rule": None},
    "prediction_run": {"prediction_run": None, "correct": None},
    "correct": {"correct": None},
}


def option_counts(cur: duckdb.DuckDBPyConnection, flt: QAFilter, dimension: str) -> dict[str, int]:
    """What choosing each value of ``dimension`` gives: the count of QA pairs matching ``flt`` with
    that dimension's condition replaced by the value (every other condition kept).

    ``dimension`` is one of :data:`OPTION_DIMENSIONS`; the keys are its values as a filter takes
    them, ``"name:part"`` for ``split`` (latest versions) and ``"correct"`` / ``"incorrect"`` for
    ``correct`` (which needs ``flt.prediction_run``).
    """
    if dimension not in OPTION_DIMENSIONS:
        raise FilterError(f"unknown option dimension {dimension!r}; expected one of {', '.join(OPTION_DIMENSIONS)}")
    parts = build_filter(cur, flt.replace(**OPTION_DIMENSIONS[dimension]))
    where, params = parts.where_sql, parts.params
    if dimension == "split":
        sql = (f"WITH latest AS (SELECT name, max(version) AS version FROM split_assignment GROUP BY name) "
               f"SELECT sa2.name || ':' || sa2.part, count(*) {parts.from_sql} "
               f"JOIN split_assignment sa2 ON sa2.episode_id = q.episode_id "
               f"JOIN latest ON latest.name = sa2.name AND latest.version = sa2.version {where} GROUP BY 1")
    elif dimension == "finding_rule":
        sql = (f"SELECT f.rule, count(DISTINCT q.qa_id) {parts.from_sql} JOIN finding f ON f.qa_id = q.qa_id "
               f"AND f.check_run = (SELECT max(check_run) FROM finding) {where} GROUP BY 1")
    elif dimension == "prediction_run":
        sql = f"SELECT p2.run_id, count(*) {parts.from_sql} JOIN prediction p2 ON p2.qa_id = q.qa_id {where} GROUP BY 1"
    elif dimension == "correct":
        if flt.prediction_run is None:
            return {}
        sql = (f"SELECT CASE WHEN p.correct THEN 'correct' WHEN NOT p.correct THEN 'incorrect' ELSE 'unscored' END, "
               f"count(*) {parts.from_sql} {where} GROUP BY 1")
    else:
        expr = {"task": "q.task", "failure_type": EFF_FAILURE_TYPE, "review_status": REVIEW_STATUS}[dimension]
        sql = f"SELECT {expr}, count(*) {parts.from_sql} {where} GROUP BY 1"
    cur.execute(sql, params)
    return {str(key): int(n) for key, n in cur.fetchall()}


def option_total(cur: duckdb.DuckDBPyConnection, flt: QAFilter, dimension: str) -> int:
    """What choosing "all" for ``dimension`` gives: the pairs matching ``flt`` without its condition."""
    if dimension not in OPTION_DIMENSIONS:
        raise FilterError(f"unknown option dimension {dimension!r}; expected one of {', '.join(OPTION_DIMENSIONS)}")
    parts = build_filter(cur, flt.replace(**OPTION_DIMENSIONS[dimension]))
    cur.execute(f"SELECT count(*) {parts.from_sql} {parts.where_sql}", parts.params)
    return int(cur.fetchall()[0][0])


def _counts(cur: duckdb.DuckDBPyConnection, sql: str) -> dict[Any, int]:
    return {key: int(n) for key, n in cur.execute(sql).fetchall()}


def stats(cur: duckdb.DuckDBPyConnection) -> dict[str, Any]:
    """Dataset statistics (what ``failatlas stats --json`` prints).

    ``by_*`` count QA pairs (the generator's failure type); ``episodes_by_*`` count episodes;
    ``by_split`` is ``{split: {part: qa count}}`` over each split's latest version.
    """
    one = cur.execute(
        "SELECT (SELECT count(*) FROM episode), (SELECT count(*) FROM qa), (SELECT count(*) FROM shard), "
        "(SELECT coalesce(max(event_id), 0) FROM annotation_event)"
    ).fetchone()
    assert one is not None
    by_split: dict[str, dict[str, int]] = {}
    episodes_by_split: dict[str, dict[str, int]] = {}
    split_sql = (
        "WITH latest AS (SELECT name, max(version) AS version FROM split_assignment GROUP BY name), "
        "sa AS (SELECT s.* FROM split_assignment s JOIN latest USING (name, version)) "
    )
    for name, part, n in cur.execute(
        split_sql + "SELECT sa.name, sa.part, count(*) FROM qa q JOIN sa ON sa.episode_id = q.episode_id GROUP BY ALL"
    ).fetchall():
        by_split.setdefault(name, {})[part] = int(n)
    for name, part, n in cur.execute(split_sql + "SELECT name, part, count(*) FROM sa GROUP BY ALL").fetchall():
        episodes_by_split.setdefault(name, {})[part] = int(n)
    status_sql = f"SELECT {REVIEW_STATUS}, count(*) FROM qa q GROUP BY ALL"
    return {
        "episodes": int(one[0]),
        "qa": int(one[1]),
        "shards": int(one[2]),
        "revision": int(one[3]),
        "by_failure_type": _counts(cur, "SELECT failure_type, count(*) FROM qa GROUP BY ALL ORDER BY 1"),
        "by_failure_mode": _counts(cur, "SELECT failure_mode, count(*) FROM qa GROUP BY ALL ORDER BY 1"),
        "by_task": _counts(cur, "SELECT task, count(*) FROM qa GROUP BY ALL ORDER BY 1"),
        "by_label": _counts(cur, "SELECT label, count(*) FROM qa GROUP BY ALL ORDER BY 1"),
        "by_split": by_split,
        "by_review_status": _counts(cur, status_sql),
        "episodes_by_failure_type": _counts(cur, "SELECT failure_type, count(*) FROM episode GROUP BY ALL ORDER BY 1"),
        "episodes_by_task": _counts(cur, "SELECT task, count(*) FROM episode GROUP BY ALL ORDER BY 1"),
        "episodes_by_split": episodes_by_split,
    }
