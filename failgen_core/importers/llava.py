"""Import a LLaVA conversation file (JSON list, or JSON Lines) with its images.

Each item ``{"id", "image", "conversations": [{"from": "human", "value": "<image>\\n..."},
{"from": "gpt", "value": "No, ..."}]}`` becomes one QA pair: the question is the first human turn
without the ``<image>`` token, the answer the first gpt turn after it, the label the answer's first
word, and the failure type the one its text names (:func:`failgen_core.importers.model.classify_answer`).
Items are grouped into episodes by a regular expression over the image name (named groups
``episode`` and, optionally, ``subtask`` and ``task``), else each item is its own episode.

Every item that cannot become a QA pair is reported with its index and id (and line, for JSON
Lines) and left out; the rest is imported.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any

from failgen_core.importers.model import DatasetImportError, ImportIssue, ImportReport, SourceInfo, SourceItem
from failgen_core.importers.model import classify_answer as _classify
from failgen_core.importers.writer import assign_missing_ids, check_out, file_sha256, safe_name, write_dataset

HUMAN_ROLES = ("human", "user")
GPT_ROLES = ("gpt", "assistant", "model")
IMAGE_TOKEN = "<image>"
_TOKEN_LINE_START = re.compile(r"^[ \t]*<image>[ \t]*\n?", re.MULTILINE)
_TOKEN_LINE_END = re.compile(r"\n?[ \t]*<image>[ \t]*$", re.MULTILINE)
_TOKEN_INLINE = re.compile(r"[ \t]*<image>[ \t]*")
_MAX_ID_CHARS = 200


def strip_image_token(text: str) -> str:
    """The human turn without its ``<image>`` token(s) and the line break beside them, trimmed."""
    text = _TOKEN_LINE_START.sub("", text)
    text = _TOKEN_LINE_END.sub("", text)
    return _TOKEN_INLINE.sub(" ", text).strip()


def compile_episode_pattern(pattern: str | None) -> re.Pattern[str] | None:
    """Compile an episode pattern; it must have a named group ``episode``.

    Raises:
        DatasetImportError: the pattern does not compile or has no ``episode`` group.
    """
    if pattern is None:
        return None
    try:
        rx = re.compile(pattern)
    except re.error as exc:
        raise DatasetImportError(f"episode pattern {pattern!r} is not a valid regular expression: {exc}") from None
    if "episode" not in rx.groupindex:
        raise DatasetImportError(f"episode pattern {pattern!r} has no named group 'episode', e.g. "
                                 r"'(?P<episode>ep\d+)_(?P<subtask>\d+)\.png'")
    return rx


def _bad_text_path(value: Any, path: str = "") -> str | None:
    """The path of the first string holding text that is not valid UTF-8 (lone surrogates), else None."""
    if isinstance(value, str):
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as exc:
            ch = value[exc.start]
            byte = f" (byte 0x{ord(ch) - 0xDC00:02x})" if 0xDC80 <= ord(ch) <= 0xDCFF else ""
            return f"{path or 'text'} at character {exc.start}{byte}"
        return None
    if isinstance(value, dict):
        for key, sub in value.items():
            found = _bad_text_path(key, f"{path}.<key>") or _bad_text_path(sub, f"{path}.{key}" if path else str(key))
            if found:
                return found
    elif isinstance(value, list):
        for i, sub in enumerate(value):
            found = _bad_text_path(sub, f"{path}[{i}]")
            if found:
                return found
    return None


def _decode(raw: bytes) -> str:
    """Text of the file: UTF-8 (a BOM is dropped); bytes that are not UTF-8 survive as lone surrogates."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    return raw.decode("utf-8", errors="surrogateescape")


def read_items(path: Path) -> Iterator[tuple[int, str, Any]]:
    """(index, where, item) of every item of a LLaVA JSON list or JSON Lines file.

    Raises:
        DatasetImportError: the file is missing, not JSON, or not a list of items.
    """
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise DatasetImportError(f"{path}: cannot read ({exc.strerror or exc})") from None
    text = _decode(raw)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        if not (path.suffix.lower() in (".jsonl", ".ndjson") or text.lstrip().startswith("{")):
            raise DatasetImportError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno} "
                                     f"column {exc.colno}") from None
        yield from _json_lines(path, text)
        return
    if isinstance(data, dict):
        for key in ("data", "annotations", "items"):
            if isinstance(data.get(key), list):
                data = data[key]
                break
        else:
            data = [data]  # a JSON Lines file of one item
    if not isinstance(data, list):
        raise DatasetImportError(f"{path}: expected a JSON list of conversation items, got a {type(data).__name__}")
    for index, item in enumerate(data):
        yield index, str(path), item


def _json_lines(path: Path, text: str) -> Iterator[tuple[int, str, Any]]:
    index = 0
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        where = f"{path}:{lineno}"
        try:
            yield index, where, json.loads(line)
        except json.JSONDecodeError as exc:
            yield index, where, _Unparsable(f"not valid JSON: {exc.msg} at column {exc.colno}")
        index += 1


class _Unparsable:
    """A JSON Lines line that is not JSON."""

    def __init__(self, message: str) -> None:
        self.message = message


def _item_id(item: dict[str, Any]) -> str | None:
    raw = item.get("id", item.get("question_id"))
    if raw is None or isinstance(raw, bool) or not isinstance(raw, str | int):
        return None
    text = str(raw)
    if not text.strip() or len(text) > _MAX_ID_CHARS or any(ord(c) < 32 or 0xD800 <= ord(c) <= 0xDFFF for c in text):
        return None
    return text


def _resolve_image(name: str, images: Path) -> Path:
    """The image file inside ``images``; raises ValueError when the path leads outside it."""
    if "\x00" in name:
        raise ValueError("path holds a NUL byte")
    if PureWindowsPath(name).drive:
        raise ValueError("path has a drive letter")
    candidate = Path(name) if PurePosixPath(name).is_absolute() else images / name
    resolved = candidate.resolve()
    base = images.resolve()
    if base not in resolved.parents:
        raise ValueError(f"it resolves to {resolved}, outside the images folder {base}")
    return resolved


def parse_item(index: int, where: str, item: Any, *, images: Path, task: str,
               pattern: re.Pattern[str] | None) -> tuple[SourceItem | None, list[ImportIssue]]:
    """One LLaVA item as a :class:`SourceItem`, or None with the errors that left it out (and any warnings)."""
    if isinstance(item, _Unparsable):
        return None, [ImportIssue(index, None, "bad_item", item.message, where)]
    if not isinstance(item, dict):
        return None, [ImportIssue(index, None, "bad_item", f"expected an object, got {type(item).__name__}", where)]
    item_id = _item_id(item)
    raw_id = item.get("id")

    def issue(kind: str, message: str) -> ImportIssue:
        return ImportIssue(index, item_id if item_id is not None else (None if raw_id is None else repr(raw_id)),
                           kind, message, where)

    bad = _bad_text_path(item)
    if bad:
        return None, [issue("non_utf8", f"text that is not valid UTF-8 in {bad}")]
    warnings: list[ImportIssue] = []
    if raw_id is not None and item_id is None:
        warnings.append(issue("bad_field", f"id {raw_id!r} is not usable as an id; a new id was derived"))
    turns = item.get("conversations")
    if not isinstance(turns, list) or not all(isinstance(t, dict) for t in turns):
        return None, [issue("bad_item", "no 'conversations' list of turns")]
    roles = [str(t.get("from", "")).lower() for t in turns]
    human = next((i for i, r in enumerate(roles) if r in HUMAN_ROLES), None)
    if human is None:
        return None, [issue("no_human_turn", "conversations have no human turn")]
    gpt = next((i for i in range(human + 1, len(turns)) if roles[i] in GPT_ROLES), None)
    if gpt is None:
        return None, [issue("no_gpt_turn", f"no gpt turn after the human turn conversations[{human}]")]
    question_raw, answer = turns[human].get("value"), turns[gpt].get("value")
    if not isinstance(question_raw, str) or not isinstance(answer, str):
        return None, [issue("bad_item", f"conversations[{human}].value and conversations[{gpt}].value must be text")]
    question = strip_image_token(question_raw)
    if not question:
        return None, [issue("bad_item", f"conversations[{human}] holds no question besides {IMAGE_TOKEN}")]
    label, failure_type, named = _classify(answer)
    if not label:
        return None, [issue("no_yes_no", f"answer conversations[{gpt}] does not start with yes or no: "
                                         f"{answer[:60]!r}")]
    if len(turns) > 2:
        warnings.append(issue("several_turns", f"{len(turns)} turns; the QA pair is conversations[{human}] and "
                                               f"conversations[{gpt}], all turns are kept"))
    if label == "no" and len(named) > 1:
        warnings.append(issue("ambiguous_failure_type", f"answer names {', '.join(sorted(named))}; "
                                                        "failure type recorded as unknown"))
    image_field = item.get("image")
    if isinstance(image_field, list):
        if len(image_field) != 1:
            return None, [issue("bad_item", f"{len(image_field)} images; one image (grid) per item expected")]
        image_field = image_field[0]
    if not isinstance(image_field, str) or not image_field.strip():
        return None, [issue("missing_image", "the item names no image")]
    try:
        image = _resolve_image(image_field, images)
    except ValueError as exc:
        return None, [issue("image_escapes", f"image {image_field!r} is refused: {exc}")]
    except OSError as exc:
        return None, [issue("unreadable_image", f"image {image_field!r}: {exc.strerror or exc}")]
    if not image.is_file():
        kind = "unreadable_image" if image.exists() else "missing_image"
        what = "is not a file" if image.exists() else f"not found in {images}"
        return None, [issue(kind, f"image {image_field!r} {what}")]
    episode_key = item_id if item_id is not None else f"item-{index}"
    subtask: int | str | None = None
    item_task = task
    if pattern is not None:
        match = pattern.search(image_field) or pattern.search(PurePosixPath(image_field).name)
        if match is None or match.group("episode") is None:
            warnings.append(issue("pattern_mismatch", f"image {image_field!r} does not match the episode pattern; "
                                                      "imported as its own episode"))
        else:
            episode_key = "episode:" + match.group("episode")
            groups = match.groupdict()
            if groups.get("subtask") is not None:
                value = groups["subtask"]
                subtask = int(value) if value.isdigit() else value
            if groups.get("task"):
                item_task = safe_name(groups["task"])
    return SourceItem(
        index=index, where=where, original_id=item_id, image=image, image_name=image_field,
        question=question, answer=answer, label=label, failure_type=failure_type, task=item_task,
        episode_key=episode_key, subtask_hint=subtask, original=item,
    ), warnings


def import_llava(json_path: Path, *, out: Path, images: Path | None = None, name: str | None = None,
                 episode_pattern: str | None = None, link_images: bool = True, workers: int = 2,
                 progress: bool = False) -> ImportReport:
    """Import a LLaVA conversation file as a dataset folder at ``out``.

    Args:
        json_path: the LLaVA JSON list (or JSON Lines file).
        out: the dataset folder to create (must not exist, or be empty).
        images: the folder image names are relative to (default: the JSON file's folder). An image
            path that leads outside it is refused.
        name: dataset name, also the task name of its episodes (default: the file's stem).
        episode_pattern: regular expression over the image name with a named group ``episode``
            (and optionally ``subtask``, ``task``); None makes every item its own episode.
        link_images: hard-link images into the dataset (copy when linking fails); False copies.
        workers: threads decoding images (thumbnails).
        progress: show a progress bar on stderr.

    Returns:
        The report: items read, QA pairs written, every left-out or remarked item with its location.

    Raises:
        DatasetImportError: the file cannot be read or parsed, the options are bad, the output is in
            the way, or no item is well-formed.
    """
    json_path = Path(json_path).absolute()
    images_dir = Path(images).absolute() if images is not None else json_path.parent
    if not images_dir.is_dir():
        raise DatasetImportError(f"images folder {images_dir} does not exist")
    check_out(Path(out))
    rx = compile_episode_pattern(episode_pattern)
    task = safe_name(name or json_path.stem)
    items: list[SourceItem] = []
    issues: list[ImportIssue] = []
    seen: dict[str, int] = {}
    total = 0
    for index, where, raw in read_items(json_path):
        total += 1
        item, found = parse_item(index, where, raw, images=images_dir, task=task, pattern=rx)
        issues += found
        if item is None:
            continue
        if item.original_id is not None:
            if item.original_id in seen:
                issues.append(ImportIssue(index, item.original_id, "duplicate_id",
                                          f"id {item.original_id!r} was already used by item {seen[item.original_id]}",
                                          where))
                continue
            seen[item.original_id] = index
        items.append(item)
    source = SourceInfo(
        format="llava", name=task, path=json_path, sha256=file_sha256(json_path),
        size_bytes=json_path.stat().st_size, images=images_dir,
        options={"images": str(images_dir), "name": name, "episode_pattern": episode_pattern,
                 "link_images": link_images},
        items=total,
    )
    return write_dataset(assign_missing_ids(items, seen), issues, out=Path(out), source=source, link=link_images, workers=workers,
                         progress=progress)
