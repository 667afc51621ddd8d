"""Exports: materialise a split of the curated labels for trainers.

Formats (files under the output folder ``DIR``; ``<part>`` is ``train``, ``val`` or ``test``):

* ``llava``: ``<part>.json``, a LLaVA conversation list (``id`` = qa_id, ``image`` relative to
  ``DIR``, ``conversations`` with a human turn ``"<image>\\n" + question`` and a gpt turn = answer).
* ``vqa``: ``questions_<part>.jsonl`` (LLaVA ``model_vqa`` input: ``question_id`` = the qa_id
  (a string), ``image``, ``text``, plus ``qa_id``) and ``answers_<part>.jsonl`` (ground truth:
  ``question_id``, ``text``, ``label``, ``qa_id``), in qa_id order. ``failatlas predict
  --predictor jsonl:`` on either file, or on ``model_vqa``'s output for it, pairs each line with
  the QA pair it names.
* ``parquet``: ``<part>.parquet`` with qa_id, episode_id, task, seed, subtask, question, answer,
  label, failure_type, failure_mode, status, image (relative path), split, and ``image_bytes``
  when asked.
* ``hf``: a Hugging Face datasets folder: ``data/<split>-00000-of-00001.parquet`` with the grid
  embedded in an ``Image`` feature (``{"bytes", "path"}``) and a ``README.md`` whose YAML header
  declares the splits and features, so ``datasets.load_dataset(DIR)`` loads it offline. The
  ``val`` part is named ``validation`` there, as HF trainers expect; an empty part is left out
  (``datasets`` cannot read an empty split file).

For ``llava``, ``vqa`` and ``parquet`` the grids are hard-linked under ``DIR`` at their dataset
path (copied when linking fails; ``images="copy"`` always copies; ``images="none"`` writes no
images and the paths stay relative to the dataset root). Rejected pairs are left out, corrected
pairs carry their corrected label, failure type and text. Every grid path must resolve inside the
dataset root, and every grid an export ships (linked, copied, embedded or as ``image_bytes``) must
pass :func:`store.integrity.check_image` (the checksum recorded when the grid was written, else
the PNG header / trailer check); pairs whose grid fails are left out and counted
(``left_out.missing_image``, split by reason in ``left_out.image_problems``: missing, unreadable,
checksum, escaping). The output folder
must lie outside the dataset root and the store's folder. ``manifest.json`` holds counts per split, task, failure type and status, the
store revision, the options and a sha256 of every data file. Rows are sorted by qa_id and no file
holds a wall-clock time, so the same store revision and options give byte-identical files.
The folder is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from annotations._files import PathResolver, parallel_map
from annotations.splits import PARTS, SplitError, parse_split_ref, resolve_version
from failgen_core.errors import FailAtlasError
from store.effective import REJECTED
from store.integrity import IMAGE_PROBLEM_KINDS, check_image
from store.items import items_table
from store.protocols import StoreLike
from store.queries import QAFilter

FORMATS = ("llava", "vqa", "parquet", "hf")
IMAGE_MODES = ("link", "copy", "none")
REQUIREMENTS = ("adjudicated",)
HF_SPLIT_NAMES = {"train": "train", "val": "validation", "test": "test"}
MANIFEST_VERSION = 1


class ExportError(FailAtlasError, ValueError):
    """An export that cannot run (bad format or split, output folder in the way)."""


@dataclass(frozen=True)
class ExportOptions:
    """What to export and how; part of the manifest."""

    format: str  # one of FORMATS
    split: str  # NAME, NAME:PART, NAME@VERSION or NAME@VERSION:PART
    images: str = "link"  # link (fall back to copy), copy, none; ignored by hf (images are embedded)
    with_image_bytes: bool = False  # parquet: add an image_bytes column
    require: str | None = None  # "adjudicated": leave out batch disagreements no reviewer settled
    exclude_suspects: int | None = None  # leave out the N most suspect pairs of the latest suspects run


@dataclass(frozen=True)
class ExportResult:
    """A finished export."""

    out_dir: Path
    rows: int  # QA pairs written, all parts together
    manifest: dict[str, Any]


# The export's columns, in file order, from the store's item table (store.items).
_EXPORT_COLUMNS = {"qa_id": "qa_id", "episode_id": "episode_id", "task": "task", "seed": "seed",
                   "subtask": "subtask", "question": "question", "answer": "explanation", "label": "label",
                   "failure_type": "failure_type", "failure_mode": "failure_mode", "status": "review_status",
                   "image": "grid_path", "split": "part"}


def _select(cur: Any, name: str, version: int, part: str | None) -> tuple[pa.Table, dict[str, int], dict[str, str]]:
    """The exported rows of a split (rejected pairs left out), the rejected count per part, the grids' checksums.

    Reads :func:`store.items.items_table`, the same query as ``Store.items``: one definition of the
    effective values (:mod:`store.effective`).
    """
    flt = QAFilter(split=name, split_version=version, split_part=part)
    table = items_table(cur, flt, include_rejected=True)
    rejected = pc.equal(table.column("review_status"), REJECTED)
    counts = pc.value_counts(table.filter(rejected).column("part")).to_pylist()
    table = table.filter(pc.invert(rejected))
    question = pc.replace_substring_regex(table.column("question"), pattern=r"^\s*<image>\s*", replacement="",
                                          max_replacements=1)
    table = table.set_column(table.schema.get_field_index("question"), "question", question)
    out = pa.table({new: table.column(old) for new, old in _EXPORT_COLUMNS.items()})
    sums = {p: h for p, h in zip(table.column("grid_path").to_pylist(), table.column("grid_sha256").to_pylist(),
                                 strict=True) if h}
    return out, {str(d["values"]): int(d["counts"]) for d in counts}, sums


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _refuse_out_inside(out_dir: Path, store: StoreLike) -> None:
    """Refuse an output folder inside the dataset root or the store's folder (links would land there)."""
    real = Path(os.path.realpath(out_dir))
    for base, what in ((store.root, "the dataset root"), (store.path.parent, "the store's folder")):
        folder = Path(os.path.realpath(base))
        if real == folder or folder in real.parents:
            raise ExportError(f"output folder {out_dir} is inside {what} {folder}; exports must be written "
                              "outside the dataset and the store (choose another out_dir)")


def _prepare_out(out_dir: Path, force: bool) -> Path:
    """Check the output folder and return the temporary folder to write into."""
    if out_dir.exists():
        if not out_dir.is_dir():
            raise ExportError(f"output {out_dir} exists and is not a folder")
        if any(out_dir.iterdir()):
            if not (out_dir / "manifest.json").is_file():
                raise ExportError(f"output folder {out_dir} is not empty and holds no FailAtlas export; "
                                  f"choose an empty or new folder")
            if not force:
                raise ExportError(f"output folder {out_dir} holds an export; use the force option to replace it")
    tmp = out_dir.with_name(f".{out_dir.name}.tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    return tmp


IMAGE_PROBLEMS = (*IMAGE_PROBLEM_KINDS, "escaping")  # why a row's grid was left out


def _check_images(store: StoreLike, paths: list[str], *, verify: bool, sums: dict[str, str] | None = None,
                  workers: int = 8) -> dict[str, str]:
    """The grids that cannot be exported: ``{path: "missing" | "unreadable" | "checksum" | "escaping"}``.

    Every path must resolve inside the dataset root ("escaping" otherwise). With ``verify`` the
    file must pass :func:`store.integrity.check_image` (``quick``: its recorded checksum in
    ``sums``, else the PNG header / trailer; nothing is decoded); without it only the path and its
    folder are checked (no file is touched: ``images="none"``).
    """
    resolve = PathResolver(store.root)
    sums = sums or {}

    def check(rel: str) -> str | None:
        if not verify:  # the path is passed on, not opened: a cheap check (no stat of the file)
            return None if resolve.folder_inside(rel) else "escaping"
        try:
            path = resolve(rel)
        except ValueError:  # PathEscapeError
            return "escaping"
        problem = check_image(path, "quick", sha256=sums.get(rel))
        return None if problem is None else problem.kind

    results = parallel_map(check, paths, workers=workers)
    return {p: r for p, r in zip(paths, results, strict=True) if r is not None}


def _place_images(store: StoreLike, paths: list[str], dest: Path, mode: str, workers: int = 1) -> set[str]:
    """Link or copy checked grids under ``dest``; return the paths that vanished meanwhile.

    Serial by default: threads made hard links slower here (they contend on the folders' inodes).
    """
    resolve = PathResolver(store.root)
    for d in sorted({os.path.dirname(p) for p in paths}):
        (dest / d).mkdir(parents=True, exist_ok=True)

    def place(rel: str) -> bool:
        try:
            src = resolve(rel)
        except ValueError:
            return False
        target = dest / rel
        if mode == "link":
            try:
                os.link(src, target)
                return True
            except FileNotFoundError:
                return False
            except OSError:
                pass  # another file system, or links not allowed: copy instead
        try:
            shutil.copyfile(src, target)
        except (FileNotFoundError, IsADirectoryError):
            return False
        return True

    ok = parallel_map(place, paths, workers=workers)
    return {p for p, good in zip(paths, ok, strict=True) if not good}


def _read_images(store: StoreLike, paths: list[str], workers: int = 8) -> dict[str, bytes | None]:
    resolve = PathResolver(store.root)

    def read(rel: str) -> bytes | None:
        try:
            return resolve(rel).read_bytes()
        except (ValueError, OSError):
            return None

    return dict(zip(paths, parallel_map(read, paths, workers=workers, chunk=64), strict=True))


def _json_lines(cur: Any, table: pa.Table, select: str) -> list[str]:
    """Render each row of ``table`` (registered as ``rows``) to one JSON text with DuckDB's to_json."""
    cur.register("rows", table)
    try:
        out = cur.sql(f"SELECT to_json({select}) FROM rows ORDER BY qa_id").to_arrow_table()
    finally:
        cur.unregister("rows")
    return out.column(0).to_pylist()


def _write_llava(cur: Any, table: pa.Table, path: Path) -> None:
    lines = _json_lines(
        cur, table,
        "{'id': qa_id, 'image': image, 'conversations': [{'from': 'human', 'value': '<image>' || chr(10) || question},"
        " {'from': 'gpt', 'value': answer}]}",
    )
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("[\n" + ",\n".join(lines) + "\n]\n" if lines else "[]\n")


def _write_vqa(cur: Any, table: pa.Table, questions: Path, answers: Path) -> None:
    # question_id is the qa_id itself (a string): model_vqa copies it into its answers, and the
    # jsonl predictor reads an id as the pair it names, so answers come back to their questions.
    q = _json_lines(cur, table, "{'question_id': qa_id, 'image': image, 'text': question, "
                                "'category': failure_type, 'qa_id': qa_id}")
    a = _json_lines(cur, table, "{'question_id': qa_id, 'text': answer, 'label': label, 'qa_id': qa_id}")
    for path, lines in ((questions, q), (answers, a)):
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write("".join(line + "\n" for line in lines))


def _write_parquet(store: StoreLike, table: pa.Table, path: Path, with_bytes: bool) -> None:
    if with_bytes:
        paths = table.column("image").to_pylist()
        data = _read_images(store, sorted(set(paths)))
        table = table.append_column("image_bytes", pa.array([data[p] for p in paths], pa.binary()))
    pq.write_table(table, path, compression="zstd", row_group_size=256_000)


def _hf_features(schema: pa.Schema) -> dict[str, Any]:
    dtypes = {pa.string(): "string", pa.int64(): "int64"}
    features: dict[str, Any] = {"image": {"_type": "Image"}}
    for f in schema:
        if f.name != "image":
            features[f.name] = {"dtype": dtypes[f.type], "_type": "Value"}
    return features


def _write_hf(store: StoreLike, tables: dict[str, pa.Table], out: Path) -> dict[str, str]:
    (out / "data").mkdir()
    files: dict[str, str] = {}
    features: dict[str, Any] = {}
    for part, table in tables.items():
        if table.num_rows == 0:
            continue  # datasets cannot read an empty split file; the manifest still counts it
        name = HF_SPLIT_NAMES[part]
        paths = table.column("image").to_pylist()
        data = _read_images(store, sorted(set(paths)))
        image = pa.StructArray.from_arrays(
            [pa.array([data[p] for p in paths], pa.binary()), pa.array(paths, pa.string())], names=["bytes", "path"]
        )
        body = table.drop_columns(["image", "split"])
        hf = pa.table({"image": image, **{n: body.column(n) for n in body.column_names}})
        features = _hf_features(hf.schema)
        meta = {"huggingface": json.dumps({"info": {"features": features}}, sort_keys=True)}
        hf = hf.replace_schema_metadata(meta)
        rel = f"data/{name}-00000-of-00001.parquet"
        pq.write_table(hf, out / rel, compression="zstd", row_group_size=100)
        files[name] = rel
    if not files:
        raise ExportError("the selection is empty: a Hugging Face folder needs at least one row")
    _write_hf_readme(out / "README.md", files, features)
    return files


def _write_hf_readme(path: Path, files: dict[str, str], features: dict[str, Any]) -> None:
    lines = ["---", "configs:", "- config_name: default", "  data_files:"]
    for name, rel in files.items():
        lines += [f"  - split: {name}", f"    path: {rel}"]
    lines += ["dataset_info:", "  features:"]
    for fname, feat in features.items():
        dtype = "image" if feat["_type"] == "Image" else feat["dtype"]
        lines += [f"  - name: {fname}", f"    dtype: {dtype}"]
    lines += ["---", "", "# FailAtlas export", "",
              "Robot-manipulation failure QA pairs (AHA-style), exported by `failatlas export --format hf`.",
              "Each row is one sub-task: a grid image (rows = cameras, columns = frames), a question, the",
              "yes/no label and the answer text. Counts and the store revision are in `manifest.json`.", ""]
    path.write_text("\n".join(lines), encoding="utf-8")


def _counts(tables: dict[str, pa.Table]) -> dict[str, Any]:
    def tally(table: pa.Table, column: str) -> dict[str, int]:
        vc = pc.value_counts(table.column(column)).to_pylist() if table.num_rows else []
        return {str(d["values"]): int(d["counts"]) for d in sorted(vc, key=lambda d: str(d["values"]))}

    return {
        "total": sum(t.num_rows for t in tables.values()),
        "per_split": {p: t.num_rows for p, t in tables.items()},
        "per_task": {p: tally(t, "task") for p, t in tables.items()},
        "per_failure_type": {p: tally(t, "failure_type") for p, t in tables.items()},
        "per_status": {p: tally(t, "status") for p, t in tables.items()},
    }


@dataclass(frozen=True)
class _Selection:
    """The rows an export ships, read under one store lock with the revision they belong to."""

    ref: Any  # the parsed split reference
    version: int
    params: dict[str, Any]  # the split's parameters
    rows: pa.Table  # effective rows of the split (rejected and unsettled pairs left out)
    rejected: dict[str, int]  # rejected pairs left out, per part
    sums: dict[str, str | None]  # grid path -> the checksum its writer recorded
    unsettled: pa.Table  # pairs left out by ``require="adjudicated"``
    suspects: pa.Table  # pairs left out by ``exclude_suspects``
    revision: int
    last_event: int


@dataclass(frozen=True)
class _Shipped:
    """The rows left after the image checks, and what was left out and why."""

    rows: pa.Table
    dropped: pa.Table
    dropped_why: list[str]  # one IMAGE_PROBLEMS kind per dropped row


def _check_options(options: ExportOptions) -> Any:
    if options.format not in FORMATS:
        raise ExportError(f"unknown export format {options.format!r}; expected one of {', '.join(FORMATS)}")
    if options.images not in IMAGE_MODES:
        raise ExportError(f"unknown image mode {options.images!r}; expected one of {', '.join(IMAGE_MODES)}")
    if options.exclude_suspects is not None and options.exclude_suspects < 0:
        raise ExportError(f"--exclude-suspects needs a count of 0 or more, got {options.exclude_suspects}")
    if options.require is not None and options.require not in REQUIREMENTS:
        raise ExportError(f"unknown requirement {options.require!r}; expected one of {', '.join(REQUIREMENTS)}")
    try:
        return parse_split_ref(options.split)
    except SplitError as exc:
        raise ExportError(str(exc)) from None


def _select_split(store: StoreLike, ref: Any, options: ExportOptions, say: Callable[[str], None]) -> _Selection:
    with store.cursor() as cur:
        try:
            version = resolve_version(cur, ref.name, ref.version)
        except SplitError as exc:
            raise ExportError(str(exc)) from None
        params = json.loads(cur.execute("SELECT params FROM split WHERE name = ? AND version = ?",
                                        [ref.name, version]).fetchall()[0][0])
        say(f"selecting split {ref.name}@{version}{':' + ref.part if ref.part else ''}")
        rows, rejected, sums = _select(cur, ref.name, version, ref.part)
        unsettled = rows.slice(0, 0)
        if options.require == "adjudicated":
            from annotations.agreement import unsettled_ids

            # Pairs whose annotators disagreed in a batch and that no reviewer has settled (read
            # under the same store lock as the selection: the store's lock is re-entrant).
            open_ids = pa.array(sorted(unsettled_ids(store)), pa.string())
            out = pc.is_in(rows.column("qa_id"), value_set=open_ids)
            unsettled, rows = rows.filter(out), rows.filter(pc.invert(out))
        suspects = rows.slice(0, 0)
        if options.exclude_suspects:
            from store.suspects import SuspectError, suspect_ids

            try:
                top = suspect_ids(store, options.exclude_suspects)
            except SuspectError as exc:
                raise ExportError(f"--exclude-suspects: {exc}") from None
            out = pc.is_in(rows.column("qa_id"), value_set=pa.array(top, pa.string()))
            suspects, rows = rows.filter(out), rows.filter(pc.invert(out))
            say(f"leaving out {suspects.num_rows:,} of the {len(top):,} most suspect pairs (in this split)")
        last_event = cur.execute("SELECT coalesce(max(event_id), 0) FROM annotation_event").fetchall()[0][0]
        revision = store.revision()  # under the same store lock as the selection: no write in between
    return _Selection(ref, version, params, rows, rejected, sums, unsettled, suspects, revision, int(last_event))


def _ship_images(store: StoreLike, rows: pa.Table, tmp: Path, *, image_mode: str, ships: bool,
                 sums: dict[str, str | None], say: Callable[[str], None]) -> _Shipped:
    """Check every grid the rows name (and link or copy it); rows whose grid fails are left out."""
    paths = sorted(set(rows.column("image").to_pylist()))
    say(f"checking {len(paths):,} grid images" + ("" if ships else " (paths only)"))
    problems = _check_images(store, paths, verify=ships, sums=sums)
    if image_mode in ("link", "copy"):
        good = [p for p in paths if p not in problems]
        say(f"{image_mode}ing {len(good):,} grid images")
        problems.update(dict.fromkeys(_place_images(store, good, tmp, image_mode), "missing"))
    if problems:
        bad = pa.array(sorted(problems), pa.string())
        keep = pc.invert(pc.is_in(rows.column("image"), value_set=bad))
        dropped, rows = rows.filter(pc.invert(keep)), rows.filter(keep)
    else:
        dropped = rows.slice(0, 0)
    dropped_why = [problems[p] for p in dropped.column("image").to_pylist()]
    if dropped.num_rows:
        why = ", ".join(f"{dropped_why.count(k)} {k}" for k in IMAGE_PROBLEMS if k in dropped_why)
        say(f"left out {dropped.num_rows:,} QA pair(s) whose grid cannot be shipped ({why}), e.g. "
            + ", ".join(sorted(dropped.column("qa_id").to_pylist())[:3]))
    return _Shipped(rows, dropped, dropped_why)


def _write_parts(store: StoreLike, fmt: str, tables: dict[str, pa.Table], tmp: Path, *,
                 with_image_bytes: bool) -> dict[str, str]:
    """Write each part's file(s) in ``fmt``; returns file key -> path relative to ``tmp``."""
    if fmt == "hf":
        return _write_hf(store, tables, tmp)
    files: dict[str, str] = {}
    with store.cursor() as cur:
        for part, table in tables.items():
            if fmt == "llava":
                _write_llava(cur, table, tmp / f"{part}.json")
                files[part] = f"{part}.json"
            elif fmt == "vqa":
                _write_vqa(cur, table, tmp / f"questions_{part}.jsonl", tmp / f"answers_{part}.jsonl")
                files[part] = f"questions_{part}.jsonl"
                files[f"{part}_answers"] = f"answers_{part}.jsonl"
            elif fmt == "parquet":
                _write_parquet(store, table, tmp / f"{part}.parquet", with_image_bytes)
                files[part] = f"{part}.parquet"
    return files


def _manifest(store: StoreLike, options: ExportOptions, sel: _Selection, shipped: _Shipped,
              tables: dict[str, pa.Table], files: dict[str, str], *, image_mode: str, tmp: Path) -> dict[str, Any]:
    parts = list(tables)
    dropped, dropped_why = shipped.dropped, shipped.dropped_why
    return {
        "manifest_version": MANIFEST_VERSION,
        "format": options.format,
        "options": asdict(options),
        "image_mode": image_mode,
        # Where relative image paths point: DIR itself, or the dataset root when not copied.
        "image_root": str(store.root) if image_mode == "none" else ".",
        "split": {"name": sel.ref.name, "version": sel.version, "parts": parts, "params": sel.params},
        "store_revision": sel.revision,
        "last_annotation_event": sel.last_event,
        "counts": _counts(tables),
        "left_out": {
            "rejected": {p: int(sel.rejected.get(p, 0)) for p in parts},
            # every row whose grid could not be shipped: missing, unreadable or escaping the root
            "missing_image": dropped.num_rows,
            "image_problems": {k: dropped_why.count(k) for k in IMAGE_PROBLEMS},
            "missing_image_examples": sorted(dropped.column("qa_id").to_pylist())[:20],
            # require="adjudicated": disagreements of assignment batches without an adjudication
            "unadjudicated": {p: int(pc.sum(pc.equal(sel.unsettled.column("split"), p)).as_py() or 0)
                              for p in parts},
            # exclude_suspects: the most suspect pairs of the latest suspects run (failatlas suspects)
            "suspects": {p: int(pc.sum(pc.equal(sel.suspects.column("split"), p)).as_py() or 0) for p in parts},
        },
        "files": {key: {"path": rel, "sha256": _sha256(tmp / rel)} for key, rel in sorted(files.items())},
    }


def export(store: StoreLike, options: ExportOptions, out_dir: Path, *, force: bool = False,
           progress: Callable[[str], None] | None = None) -> ExportResult:
    """Export a split (or one part of it) of the store's curated labels.

    Args:
        store: An open :class:`store.Store`.
        options: Format, split reference and image handling.
        out_dir: The output folder; it must be new, empty, or (with ``force``) a previous export.
        force: Replace a previous export in ``out_dir``.
        progress: Called with a short message per stage (the CLI prints them).

    Returns:
        The folder, the number of rows and the manifest.

    Raises:
        ExportError: Bad options, unknown split, or an output folder that cannot be used.
    """
    say = progress or (lambda _msg: None)
    ref = _check_options(options)
    out_dir = Path(out_dir)
    _refuse_out_inside(out_dir, store)
    sel = _select_split(store, ref, options, say)
    tmp = _prepare_out(out_dir, force)
    try:
        image_mode = "embedded" if options.format == "hf" else options.images
        ships = image_mode != "none" or options.with_image_bytes  # the export carries image files or bytes
        shipped = _ship_images(store, sel.rows, tmp, image_mode=image_mode, ships=ships, sums=sel.sums, say=say)
        rows = shipped.rows
        tables = {p: rows.filter(pc.equal(rows.column("split"), p)) for p in ([ref.part] if ref.part else PARTS)}
        say(f"writing {rows.num_rows:,} rows as {options.format}")
        files = _write_parts(store, options.format, tables, tmp, with_image_bytes=options.with_image_bytes)
        manifest = _manifest(store, options, sel, shipped, tables, files, image_mode=image_mode, tmp=tmp)
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        if out_dir.exists():
            shutil.rmtree(out_dir)  # empty, or a previous export (checked by _prepare_out)
        tmp.rename(out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ExportResult(out_dir=out_dir, rows=rows.num_rows, manifest=manifest)
