"""Import a Hugging Face ``datasets`` folder (Parquet files, or ``save_to_disk`` Arrow files) with an image column.

A folder written by ``failatlas export --format hf`` round-trips: its ``qa_id``, ``episode_id``,
``task``, ``seed``, ``subtask``, ``label``, ``failure_type`` and image path are kept, so exporting
the imported dataset (with a split of the same parameters, recorded in ``dataset.json``) gives
the same rows. Other folders need an image column (an ``Image`` feature ``{"bytes", "path"}``, raw
bytes, or a path relative to the folder) and either ``question`` + ``answer`` columns (also read:
``text`` / ``prompt``, ``explanation`` / ``response``) or a LLaVA ``conversations`` column.

The review status of an exported row is not imported: the imported text is the new original.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from failgen_core.dataset.vocabulary import FAILURE_MODES, NOMINAL, UNKNOWN
from failgen_core.importers.llava import GPT_ROLES, HUMAN_ROLES, strip_image_token
from failgen_core.importers.model import (
    DatasetImportError,
    ImportIssue,
    ImportReport,
    SourceInfo,
    SourceItem,
    classify_answer,
)
from failgen_core.importers.writer import assign_missing_ids, check_out, file_sha256, safe_name, write_dataset

QUESTION_COLUMNS = ("question", "text", "prompt", "query")
ANSWER_COLUMNS = ("answer", "explanation", "response", "output")
_SPLIT_FILE = re.compile(r"^(?P<split>[A-Za-z0-9_.]+?)-\d{5}-of-\d{5}$")
_GRID_PATH = re.compile(r"^grids/[A-Za-z0-9_.-]+(?:/[A-Za-z0-9_.-]+)*\.[A-Za-z0-9]+$")
_KNOWN_TYPES = {NOMINAL, UNKNOWN, *FAILURE_MODES}


def data_files(folder: Path) -> list[Path]:
    """The Parquet (or else Arrow) files of a datasets folder, sorted by path."""
    files = sorted(p for p in folder.rglob("*.parquet") if not any(part.startswith(".") for part in p.parts[-3:]))
    if not files:
        files = sorted(p for p in folder.rglob("*.arrow") if not p.name.startswith("cache-"))
    return files


def _split_of(path: Path, folder: Path) -> str:
    match = _SPLIT_FILE.match(path.stem)
    if match:
        return match.group("split")
    if path.suffix == ".arrow" and path.parent != folder:
        return path.parent.name  # save_to_disk of a DatasetDict: <split>/data-00000-of-00001.arrow
    return path.stem


def _batches(path: Path) -> tuple[pa.Schema, Iterator[pa.RecordBatch]]:
    """The schema and record batches of a data file (read batch by batch: image columns can be large)."""
    if path.suffix == ".parquet":
        pf = pq.ParquetFile(path)
        return pf.schema_arrow, pf.iter_batches(batch_size=256)
    source = pa.memory_map(str(path))
    try:
        reader: Any = pa.ipc.open_stream(source)
        return reader.schema, iter(reader)
    except pa.ArrowInvalid:
        file_reader = pa.ipc.open_file(source)
        return file_reader.schema, (file_reader.get_batch(i) for i in range(file_reader.num_record_batches))


def _folder_digest(files: list[Path], folder: Path) -> tuple[str, int]:
    digest = hashlib.sha256()
    size = 0
    for path in files:
        digest.update(f"{path.relative_to(folder).as_posix()}\0{file_sha256(path)}\n".encode())
        size += path.stat().st_size
    return digest.hexdigest(), size


def _image_column(schema: pa.Schema) -> str | None:
    if "image" in schema.names:
        return "image"
    for f in schema:
        if pa.types.is_struct(f.type) and {"bytes", "path"} <= {c.name for c in f.type}:
            return f.name
    for f in schema:
        if pa.types.is_binary(f.type) or pa.types.is_large_binary(f.type):
            return f.name
    return None


def _rows(files: list[Path], folder: Path) -> Iterator[tuple[int, str, str, dict[str, Any]]]:
    """(index, where, split, row) over every file; raises DatasetImportError on an unreadable file."""
    index = 0
    for path in files:
        try:
            schema, batches = _batches(path)
        except Exception as exc:  # pyarrow raises several types for damaged files
            raise DatasetImportError(f"{path}: unreadable ({exc})") from None
        column = _image_column(schema)
        if column is None:
            raise DatasetImportError(f"{path}: no image column (an Image feature, bytes, or 'image' paths); "
                                     f"columns: {', '.join(schema.names)}")
        split = _split_of(path, folder)
        row_no = 0
        try:
            for batch in batches:
                for row in batch.to_pylist():
                    yield index, f"{path} row {row_no}", split, {"__image_column__": column, **row}
                    index += 1
                    row_no += 1
        except (pa.ArrowException, OSError) as exc:
            raise DatasetImportError(f"{path}: unreadable after row {row_no} ({exc})") from None


def _image_source(value: Any, folder: Path) -> tuple[bytes | Path | None, str, str | None]:
    """(bytes or file, name, problem) of an image cell."""
    path_text: str | None = None
    data: bytes | None = None
    if isinstance(value, dict):
        data, path_text = value.get("bytes"), value.get("path")
    elif isinstance(value, bytes | bytearray):
        data = bytes(value)
    elif isinstance(value, str):
        path_text = value
    name = path_text or ""
    if data:
        return bytes(data), name, None
    if not path_text:
        return None, name, "the image cell holds neither bytes nor a path"
    candidate = (folder / path_text).resolve()
    if folder.resolve() not in candidate.parents:
        return None, name, f"image path {path_text!r} leads outside the folder {folder}"
    if not candidate.is_file():
        return None, name, f"image {path_text!r} not found in {folder}"
    return candidate, name, None


def _text(value: Any) -> str | None:
    return value if isinstance(value, str) else None


def parse_row(index: int, where: str, split: str, row: dict[str, Any], *, folder: Path, task: str
              ) -> tuple[SourceItem | None, list[ImportIssue]]:
    """One row as a :class:`SourceItem`, or None with the errors that left it out (and any warnings)."""
    raw_id = row.get("qa_id", row.get("id"))
    item_id = str(raw_id) if isinstance(raw_id, str | int) and not isinstance(raw_id, bool) and str(raw_id) else None

    def issue(kind: str, message: str) -> ImportIssue:
        return ImportIssue(index, item_id, kind, message, where)

    for key, value in row.items():
        if isinstance(value, str):
            try:
                value.encode("utf-8")
            except UnicodeEncodeError:
                return None, [issue("non_utf8", f"column {key} holds text that is not valid UTF-8")]
    warnings: list[ImportIssue] = []
    question = _text(next((row[c] for c in QUESTION_COLUMNS if row.get(c) is not None), None))
    answer = _text(next((row[c] for c in ANSWER_COLUMNS if row.get(c) is not None), None))
    turns = row.get("conversations")
    if (question is None or answer is None) and isinstance(turns, list):
        roles = [str((t or {}).get("from", "")).lower() for t in turns]
        human = next((i for i, r in enumerate(roles) if r in HUMAN_ROLES), None)
        if human is None:
            return None, [issue("no_human_turn", "conversations have no human turn")]
        gpt = next((i for i in range(human + 1, len(turns)) if roles[i] in GPT_ROLES), None)
        if gpt is None:
            return None, [issue("no_gpt_turn", f"no gpt turn after conversations[{human}]")]
        question, answer = _text(turns[human].get("value")), _text(turns[gpt].get("value"))
        if len(turns) > 2:
            warnings.append(issue("several_turns", f"{len(turns)} turns; the first human/gpt pair is the QA pair"))
    if question is None:
        return None, [issue("no_human_turn", f"no question column ({', '.join(QUESTION_COLUMNS)}) or conversations")]
    if answer is None:
        return None, [issue("no_gpt_turn", f"no answer column ({', '.join(ANSWER_COLUMNS)}) or gpt turn")]
    question = strip_image_token(question)
    word_label, failure_type, named = classify_answer(answer)
    label = row.get("label") if row.get("label") in ("yes", "no") else word_label
    if not label:
        return None, [issue("no_yes_no", f"the answer does not start with yes or no and no label column: {answer[:60]!r}")]
    if word_label and label != word_label:
        warnings.append(issue("label_mismatch", f"label column says {label!r}, the answer starts with {word_label!r}"))
    given_type = row.get("failure_type")
    if isinstance(given_type, str) and given_type in _KNOWN_TYPES:
        failure_type = given_type
    elif given_type is not None:
        warnings.append(issue("bad_field", f"failure_type {given_type!r} is unknown; derived {failure_type!r} from the answer"))
    elif label == "no" and len(named) > 1:
        warnings.append(issue("ambiguous_failure_type", f"answer names {', '.join(sorted(named))}"))
    image, image_name, problem = _image_source(row.get(row["__image_column__"]), folder)
    if image is None:
        kind = "image_escapes" if problem and "outside" in problem else "missing_image"
        return None, [issue(kind, problem or "no image")]
    row_task = row.get("task")
    item_task = safe_name(row_task) if isinstance(row_task, str) and row_task.strip() else task
    episode_id = row.get("episode_id") if isinstance(row.get("episode_id"), str) and row.get("episode_id") else None
    seed = row.get("seed") if isinstance(row.get("seed"), int) and not isinstance(row.get("seed"), bool) else None
    subtask = row.get("subtask") if isinstance(row.get("subtask"), int) and row.get("subtask", -1) >= 0 else None
    grid_path = image_name if image_name and _GRID_PATH.match(image_name) and ".." not in image_name else None
    original = {k: v for k, v in row.items() if k != "__image_column__" and k != row["__image_column__"]}
    original["split"] = original.get("split", split)
    original["image_path"] = image_name or None
    return SourceItem(
        index=index, where=where, original_id=item_id, image=image, image_name=image_name or f"row-{index}",
        question=question, answer=answer, label=str(label), failure_type=failure_type, task=item_task,
        episode_key=episode_id or (item_id if item_id is not None else f"row-{index}"), subtask_hint=subtask,
        qa_id=item_id, episode_id=episode_id, seed=seed, grid_path=grid_path, original=_jsonable(original),
    ), warnings


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, bytes | bytearray):
        return f"<{len(value)} bytes>"
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return str(value)


def import_hf(folder: Path, *, out: Path, name: str | None = None, link_images: bool = True, workers: int = 2,
              progress: bool = False) -> ImportReport:
    """Import a Hugging Face datasets folder as a dataset folder at ``out``.

    Args:
        folder: the datasets folder (``data/<split>-00000-of-00001.parquet``, or Arrow files).
        out: the dataset folder to create (must not exist, or be empty).
        name: dataset name, the task of rows without a ``task`` column (default: the folder's name).
        link_images: hard-link image files (those named by path, and the spooled copies of image bytes).
        workers: threads decoding images.
        progress: show a progress bar on stderr.

    Returns:
        The import report.

    Raises:
        DatasetImportError: the folder holds no readable data file with an image column, the output
            is in the way, or no row is well-formed.
    """
    folder = Path(folder).absolute()
    if not folder.is_dir():
        raise DatasetImportError(f"{folder} is not a folder")
    check_out(Path(out))
    files = data_files(folder)
    if not files:
        raise DatasetImportError(f"{folder}: no .parquet or .arrow data files")
    task = safe_name(name or folder.name)
    items: list[SourceItem] = []
    issues: list[ImportIssue] = []
    seen: dict[str, int] = {}
    total = 0
    # Image bytes go to a spool folder beside the output as they are read (one file per distinct
    # image), so memory stays flat however large the folder; the spool is removed at the end.
    spool = Path(out).absolute().with_name(f".{Path(out).name}.spool-{os.getpid()}")
    shutil.rmtree(spool, ignore_errors=True)
    spool.mkdir()
    try:
        for index, where, split, row in _rows(files, folder):
            total += 1
            item, found = parse_row(index, where, split, row, folder=folder, task=task)
            issues += found
            if item is None:
                continue
            if isinstance(item.image, bytes):
                item = replace(item, image=_spool(spool, item.image))
            if item.original_id is not None:
                if item.original_id in seen:
                    issues.append(ImportIssue(index, item.original_id, "duplicate_id",
                                              f"id {item.original_id!r} was already used by item "
                                              f"{seen[item.original_id]}", where))
                    continue
                seen[item.original_id] = index
            items.append(item)
        return _write(folder, files, out, items, issues, seen, total, task=task, name=name,
                      link_images=link_images, workers=workers, progress=progress)
    finally:
        shutil.rmtree(spool, ignore_errors=True)


def _spool(spool: Path, data: bytes) -> Path:
    path = spool / hashlib.sha256(data).hexdigest()
    if not path.exists():
        path.write_bytes(data)
    return path


def _write(folder: Path, files: list[Path], out: Path, items: list[SourceItem], issues: list[ImportIssue],
           seen: dict[str, int], total: int, *, task: str, name: str | None, link_images: bool, workers: int,
           progress: bool) -> ImportReport:
    sha, size = _folder_digest(files, folder)
    extra: dict[str, Any] = {"data_files": [p.relative_to(folder).as_posix() for p in files]}
    manifest = folder / "manifest.json"
    if manifest.is_file():  # a FailAtlas export: keep its split parameters to recreate the split
        try:
            data = json.loads(manifest.read_text(encoding="utf-8"))
            extra["export_manifest"] = {"split": data.get("split"), "store_revision": data.get("store_revision")}
        except (OSError, ValueError):
            pass
    source = SourceInfo(
        format="hf", name=task, path=folder, sha256=sha, size_bytes=size, images=None,
        options={"name": name, "link_images": link_images}, items=total, extra=extra,
    )
    return write_dataset(assign_missing_ids(items, seen), issues, out=Path(out), source=source, link=link_images, workers=workers,
                         progress=progress)
