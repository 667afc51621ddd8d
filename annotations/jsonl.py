"""Corrections as JSONL: one event per line, so labels round-trip with other tools.

Export writes every ``annotation_event`` row (or only the latest per pair) in event order with
keys in a fixed order and timestamps in ISO 8601 (UTC).

Import reads lines in that format or a simpler one. A line is a JSON object with ``qa_id`` and at
least one of:

* ``label`` / ``new_label``: ``"yes"`` or ``"no"``;
* ``failure_type`` / ``new_failure_type``: one of the failure types;
* ``explanation`` / ``new_explanation``: plain text (sanitised, at most 2,000 characters);
* ``status`` / ``new_status``: a review status, or ``action`` ``"accept"`` / ``"reject"``.

``author`` and ``note`` are kept when present; other keys (``event_id``, ``old_*``,
``created_at``, ...) are ignored. ``base_revision`` is checked only in strict mode, since
revisions are local to one store. Malformed lines are reported with their line numbers and the
rest are applied in one transaction; lines that change nothing are counted, not written.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO, Any

from annotations.corrections import EVENT_COLUMNS, Change, ConflictError, apply_changes, get_labels
from annotations.text import (
    TextError,
    clean_author,
    clean_explanation,
    clean_failure_type,
    clean_label,
    clean_note,
    clean_status,
)
from store.protocols import StoreLike

MAX_LINE_CHARS = 100_000  # a longer line is reported, not parsed


@dataclass(frozen=True)
class LineError:
    """A line of an import that was not applied."""

    line: int  # 1-based line number
    message: str

    def __str__(self) -> str:
        return f"line {self.line}: {self.message}"


@dataclass(frozen=True)
class ParsedLine:
    """A valid import line and the change it asks for."""

    line: int
    change: Change


@dataclass(frozen=True)
class ImportReport:
    """What an import did."""

    applied: int  # events written
    unchanged: int  # valid lines that changed nothing
    errors: tuple[LineError, ...]  # lines not applied, in line order
    lines: int  # non-blank lines read

    def summary(self) -> str:
        """One line for the CLI."""
        return (f"{self.lines} lines: {self.applied} applied, {self.unchanged} unchanged, "
                f"{len(self.errors)} rejected")


def _pick(obj: dict[str, Any], *keys: str) -> Any:
    for key in keys:
        if key in obj and obj[key] is not None:
            return obj[key]
    return None


def parse_line(text: str, line: int) -> ParsedLine | LineError:
    """Validate one line of an import (no store access).

    Args:
        text: The line without its newline.
        line: Its 1-based number, for messages.

    Returns:
        The parsed change, or the error to report.
    """
    if len(text) > MAX_LINE_CHARS:
        return LineError(line, f"line is {len(text):,} characters long; the limit is {MAX_LINE_CHARS:,}")
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        return LineError(line, f"invalid JSON at column {exc.colno}: {exc.msg}")
    if not isinstance(obj, dict):
        return LineError(line, f"expected a JSON object, got {type(obj).__name__}")
    qa_id = obj.get("qa_id")
    if not isinstance(qa_id, str) or not qa_id:
        return LineError(line, "missing 'qa_id' (a non-empty string)")
    action = obj.get("action")
    if action is not None and action not in ("edit", "accept", "reject", "undo", "import"):
        return LineError(line, f"unknown action {action!r}")
    try:
        label = _pick(obj, "new_label", "label")
        failure_type = _pick(obj, "new_failure_type", "failure_type")
        explanation = _pick(obj, "new_explanation", "explanation")
        status = _pick(obj, "new_status", "status")
        author = obj.get("author")
        base = obj.get("base_revision")
        change = Change(
            qa_id=qa_id,
            action="import",
            label=None if label is None else clean_label(label),
            failure_type=None if failure_type is None else clean_failure_type(failure_type),
            explanation=None if explanation is None else clean_explanation(explanation),
            status=None if status is None else clean_status(status),
            note=clean_note(obj.get("note")),
            author=None if author is None else clean_author(author),
            base_revision=None if base is None else _revision(base),
        )
    except TextError as exc:
        return LineError(line, str(exc))
    if status is None and action in ("accept", "reject"):
        change = replace(change, status="rejected" if action == "reject" else None)
    if (change.label, change.failure_type, change.explanation, change.status) == (None, None, None, None) \
            and action not in ("accept", "reject"):
        return LineError(line, "nothing to apply: give a label, failure_type, explanation, status or action")
    return ParsedLine(line, change)


def _revision(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise TextError(f"base_revision must be a non-negative integer, got {value!r}")
    return value


def parse_lines(lines: Iterable[str]) -> tuple[list[ParsedLine], list[LineError], int]:
    """Validate every line; blank lines are skipped. Returns (parsed, errors, non-blank count)."""
    parsed: list[ParsedLine] = []
    errors: list[LineError] = []
    count = 0
    for number, raw in enumerate(lines, start=1):
        text = raw.rstrip("\r\n")
        if not text.strip():
            continue
        count += 1
        result = parse_line(text, number)
        (errors if isinstance(result, LineError) else parsed).append(result)  # type: ignore[arg-type]
    return parsed, errors, count


def import_corrections(store: StoreLike, source: Path | IO[str] | Iterable[str], *, author: str,
                       strict: bool = False) -> ImportReport:
    """Apply a corrections JSONL file: bad lines are reported, the rest applied in one transaction.

    Args:
        store: An open :class:`store.Store`.
        source: A path, an open text file or an iterable of lines.
        author: Author of events whose line names none.
        strict: Refuse lines whose ``base_revision`` is not the pair's current revision.

    Returns:
        The counts and the rejected lines with their numbers.
    """
    if isinstance(source, Path | str):
        with open(source, encoding="utf-8", errors="replace") as fh:
            parsed, errors, count = parse_lines(fh)
    else:
        parsed, errors, count = parse_lines(source)
    known = get_labels(store, [p.change.qa_id for p in parsed])
    good: list[ParsedLine] = []
    for p in parsed:
        if p.change.qa_id not in known:
            errors.append(LineError(p.line, f"unknown QA pair {p.change.qa_id!r}"))
        else:
            good.append(p)
    # With strict, revisions are checked inside the write transaction (apply_changes), against the
    # revision each line would meet: a line based on the revision written by the line before it
    # (which its author cannot know) is a conflict, as is a save that landed after this read.
    changes = [p.change if strict else replace(p.change, base_revision=None) for p in good]
    conflicts: list[tuple[int, ConflictError]] = []
    events = apply_changes(store, changes, author=author, strict=strict, conflicts=conflicts) if changes else []
    for index, exc in conflicts:
        errors.append(LineError(good[index].line, f"conflict: based on revision {exc.base_revision}, the pair is "
                                                  f"at revision {exc.revision} (changed by {exc.updated_by or 'someone'})"))
    changes = [c for i, c in enumerate(changes) if i not in {j for j, _ in conflicts}]
    errors.sort(key=lambda e: e.line)
    return ImportReport(applied=len(events), unchanged=len(changes) - len(events), errors=tuple(errors),
                        lines=count)


def _event_json(row: tuple[Any, ...]) -> str:
    obj = dict(zip(EVENT_COLUMNS, row, strict=True))
    obj["created_at"] = obj["created_at"].isoformat() + "Z"
    return json.dumps(obj, ensure_ascii=False)


def export_corrections(store: StoreLike, target: Path | IO[str], *, latest_only: bool = False) -> int:
    """Write annotation events as JSONL, oldest first.

    Args:
        store: An open :class:`store.Store`.
        target: A path (written atomically) or an open text file.
        latest_only: Only the last event of each pair (enough to reproduce the current labels).

    Returns:
        The number of lines written.
    """
    cols = ", ".join(EVENT_COLUMNS)
    where = ("WHERE event_id IN (SELECT max(event_id) FROM annotation_event GROUP BY qa_id)"
             if latest_only else "")
    with store.cursor() as cur:
        rows = cur.execute(f"SELECT {cols} FROM annotation_event {where} ORDER BY event_id").fetchall()
    text = "".join(_event_json(r) + "\n" for r in rows)
    if isinstance(target, Path | str):
        path = Path(target)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    else:
        target.write(text)
    return len(rows)
