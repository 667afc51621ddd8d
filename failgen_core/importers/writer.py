"""Write imported items as an ordinary dataset folder that ``ingest`` accepts.

Layout of an imported dataset::

    ROOT/dataset.json                       "source": "import", provenance, thumbnail/view convention
    ROOT/shards/<shard_id>/                 episodes / keyframes / steps / objects / qa .parquet,
                                            errors.jsonl (every located issue), shard.json
    ROOT/grids/<task>/<episode_id>/<subtask>.<ext>          the image, same bytes as the source
    ROOT/grids/<task>/<episode_id>/thumbs/<subtask>.png     thumbnail, longer side <= 256
    ROOT/grids/<task>/<episode_id>/views/<subtask>.<ext>    downscaled view, only for grids > 4096 px

Imported episodes have no trajectory: ``keyframes``, ``steps`` and ``objects`` hold no rows for
them, ``num_steps`` is 0, and ``failure_spec`` is ``{"source": "import", ...}``. They carry no failed
sub-task either (``failed_subtask`` and ``failure_keyframe`` are null): the source gave labels,
not a measured outcome. ``params`` holds, per sub-task, the item's original id, index, image
name, image size, thumbnail and view paths and everything the source said (``"original"``).

The whole folder is written under a temporary name beside ``ROOT`` and renamed when complete.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path, PurePosixPath
from typing import Any

from tqdm import tqdm

from failgen_core.dataset import ids
from failgen_core.dataset.records import (
    GENERATOR_VERSION,
    EpisodeRecord,
    QARecord,
    file_checksum,
)
from failgen_core.dataset.shards import commit_shard, temporary_shard_folder, write_shard
from failgen_core.dataset.vocabulary import NOMINAL, UNKNOWN
from failgen_core.importers.images import (
    THUMB_MAX_SIDE,
    VIEW_MAX_SIDE,
    ImageProblem,
    PlacedImage,
    extension_for,
    place_image,
    probe,
    thumbnail_path,
    view_path,
)
from failgen_core.importers.model import (
    IMPORTER_VERSION,
    DatasetImportError,
    ImportIssue,
    ImportReport,
    SourceInfo,
    SourceItem,
    failure_mode_of,
)

_STAGING = "grids/.staging"
_SAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def safe_name(text: str, *, fallback: str = "imported") -> str:
    """A file-system-safe task / dataset name: letters, digits, ``_ . -``; never hidden or empty."""
    name = _SAFE.sub("_", text).strip("._-")[:64]
    return name or fallback


def file_sha256(path: Path) -> str:
    """The sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def assign_missing_ids(items: Sequence[SourceItem], used: dict[str, int]) -> list[SourceItem]:
    """Give every item without an id of its own a derived one that no original id (``used``) takes."""
    out = []
    for item in items:
        if item.qa_id is None and item.original_id is None:
            candidate = ids.stable_hash("import-qa", item.task, item.episode_key, item.index)
            while candidate in used:
                candidate = ids.stable_hash("import-qa", candidate)
            used[candidate] = item.index
            item = replace(item, qa_id=candidate)
        out.append(item)
    return out


@dataclass(frozen=True)
class _Placed:
    item: SourceItem
    image: PlacedImage  # at its staging path


def check_out(out: Path) -> None:
    """Refuse an output folder in the way (a file, a folder that is not empty, a missing parent).

    Raises:
        DatasetImportError: naming the folder and what to do.
    """
    out = Path(out).absolute()
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        kind = "a file" if not out.is_dir() else "a folder that is not empty"
        raise DatasetImportError(f"output {out} is {kind}; choose a new or empty folder")
    if not out.parent.is_dir():
        raise DatasetImportError(f"folder {out.parent} does not exist (output {out})")


def _prepare_out(out: Path) -> Path:
    """Refuse an output in the way; return the temporary folder to write into (beside ``out``)."""
    check_out(out)
    tmp = out.with_name(f".{out.name}.import-tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    return tmp


def _stage_images(items: Sequence[SourceItem], tmp: Path, *, link: bool, workers: int,
                  progress: bool) -> tuple[list[_Placed], list[ImportIssue]]:
    """Decode and place every item's image under a staging name; items whose image fails become issues.

    An image used by several items is decoded once; the others get hard links of its files.
    """
    first_of: dict[str, int] = {}
    for item in items:
        key = _source_key(item.image)
        first_of.setdefault(key, item.index)
    by_index = {item.index: item for item in items}

    def stage(index: int) -> PlacedImage:
        item = by_index[index]
        suffix = PurePosixPath(item.image_name).suffix
        ext = extension_for(probe(item.image), suffix)
        return place_image(item.image, tmp, f"{_STAGING}/{index}{ext}", link=link)

    unique = sorted(set(first_of.values()))
    done: dict[int, PlacedImage | ImageProblem] = {}
    bar = tqdm(total=len(unique), unit="image", desc="import", disable=not progress, leave=False)

    def run(index: int) -> tuple[int, PlacedImage | ImageProblem]:
        try:
            return index, stage(index)
        except ImageProblem as exc:
            return index, exc
        except Exception as exc:  # noqa: BLE001 - Pillow raises many types on odd files: one bad image is data
            return index, ImageProblem(f"image cannot be decoded: {type(exc).__name__}: {exc}")

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        for index, result in pool.map(run, unique):
            done[index] = result
            bar.update(1)
    bar.close()
    placed: list[_Placed] = []
    issues: list[ImportIssue] = []
    for item in items:
        origin = first_of[_source_key(item.image)]
        result = done[origin]
        if isinstance(result, ImageProblem):
            issues.append(ImportIssue(item.index, item.original_id, result.kind, f"image {item.image_name!r}: {result}",
                                      item.where))
            continue
        if origin != item.index:  # a second item on the same source image: link the first one's files
            ext = PurePosixPath(result.grid_path).suffix
            grid = f"{_STAGING}/{item.index}{ext}"
            pairs = [(result.grid_path, grid), (result.thumb_path, thumbnail_path(grid))]
            if result.view_path != result.grid_path:
                pairs.append((result.view_path, view_path(grid)))
            for src, dst in pairs:
                (tmp / dst).parent.mkdir(parents=True, exist_ok=True)
                _link(tmp / src, tmp / dst)
            result = replace(result, grid_path=grid, thumb_path=thumbnail_path(grid),
                             view_path=grid if result.view_path == result.grid_path else view_path(grid))
        placed.append(_Placed(item, result))
    return placed, issues


def _link(src: Path, dst: Path) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copyfile(src, dst)


def _source_key(image: Path | bytes) -> str:
    if isinstance(image, bytes):
        return "bytes:" + hashlib.sha256(image).hexdigest()
    return "file:" + str(image)


def _assign_subtasks(items: list[_Placed]) -> tuple[list[tuple[int, _Placed]], list[ImportIssue]]:
    """Sub-task numbers of one episode's items (source order), renumbering clashes after the largest."""
    issues: list[ImportIssue] = []
    hints = [p.item.subtask_hint for p in items]
    if all(isinstance(h, int) and h >= 0 for h in hints):
        wanted = [int(h) for h in hints]  # type: ignore[arg-type]
    else:  # names (or nothing): order of first appearance
        order: dict[Any, int] = {}
        wanted = []
        for h, p in zip(hints, items, strict=True):
            key = p.item.index if h is None else h
            wanted.append(order.setdefault(key, len(order)))
    taken: set[int] = set()
    out: list[tuple[int, _Placed]] = []
    for k, p in zip(wanted, items, strict=True):
        if k in taken:
            new = max(taken | set(wanted)) + 1
            issues.append(ImportIssue(p.item.index, p.item.original_id, "subtask_renumbered",
                                      f"sub-task {k} of episode {p.item.episode_key!r} is already taken; "
                                      f"imported as sub-task {new}", p.item.where))
            k = new
        taken.add(k)
        out.append((k, p))
    return out, issues


def _episode_type(items: Sequence[SourceItem]) -> str:
    """The episode's failure type: ``none`` when every answer is yes, the one type its "no" answers name, else unknown."""
    noes = [i for i in items if i.label == "no"]
    if not noes:
        return NOMINAL
    known = {i.failure_type for i in noes} - {NOMINAL, UNKNOWN}
    return next(iter(known)) if len(known) == 1 else UNKNOWN


def _seed(task: str, episode_key: str) -> int:
    return int(ids.stable_hash("import-seed", task, episode_key, length=8), 16)


def write_dataset(items: Sequence[SourceItem], issues: Sequence[ImportIssue], *, out: Path, source: SourceInfo,
                  link: bool = True, workers: int = 2, progress: bool = False) -> ImportReport:
    """Write the well-formed items as a dataset folder at ``out`` (atomically: temp name, then rename).

    Args:
        items: the well-formed items, in source order.
        issues: the issues found while reading the source (kept in the report and errors.jsonl).
        out: the dataset folder to create; it must not exist or be empty.
        source: provenance, recorded in ``dataset.json``.
        link: hard-link image files instead of copying them.
        workers: threads decoding images.
        progress: show a progress bar on stderr.

    Returns:
        The report (items, QA pairs, episodes, every issue with its location).

    Raises:
        DatasetImportError: ``out`` is in the way, or no item could be imported.
    """
    start = time.perf_counter()
    out = Path(out).absolute()
    all_issues = list(issues)
    if not items:
        raise DatasetImportError(_nothing_message(source, all_issues))
    tmp = _prepare_out(out)
    try:
        placed, image_issues = _stage_images(items, tmp, link=link, workers=workers, progress=progress)
        all_issues += image_issues
        if not placed:
            raise DatasetImportError(_nothing_message(source, all_issues))
        shard_id = "import-" + ids.stable_hash("import", source.format, source.sha256, source.options, length=12)
        episodes, qa, ep_issues, images_bytes = _records(placed, tmp, shard_id)
        all_issues += ep_issues
        all_issues.sort(key=lambda i: (i.index, i.kind))
        shutil.rmtree(tmp / _STAGING, ignore_errors=True)
        _write_shard(tmp, shard_id, episodes, qa, all_issues, source, start)
        _write_dataset_json(tmp, source, shard_id, episodes, qa, all_issues)
        if out.exists():
            out.rmdir()  # empty (checked by _prepare_out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ImportReport(root=out, shard_id=shard_id, items=source.items, imported=len(qa), episodes=len(episodes),
                        images_bytes=images_bytes, issues=tuple(all_issues), seconds=time.perf_counter() - start)


def _nothing_message(source: SourceInfo, issues: Sequence[ImportIssue]) -> str:
    head = f"{source.path}: no well-formed item to import ({source.items} items, {len(issues)} problems)"
    lines = [i.located() for i in issues[:10]]
    more = [f"... and {len(issues) - 10} more"] if len(issues) > 10 else []
    return "\n".join([head, *lines, *more])


def _records(placed: list[_Placed], tmp: Path, shard_id: str
             ) -> tuple[list[EpisodeRecord], list[QARecord], list[ImportIssue], int]:
    groups: dict[tuple[str, str], list[_Placed]] = {}
    for p in placed:
        groups.setdefault((p.item.task, p.item.episode_key), []).append(p)
    episodes: list[EpisodeRecord] = []
    qa: list[QARecord] = []
    issues: list[ImportIssue] = []
    taken_paths: set[str] = set()
    images_bytes = 0
    for (task, key), members in groups.items():
        first = members[0].item
        episode_id = first.episode_id or ids.stable_hash("import-episode", task, key)
        numbered, renumbered = _assign_subtasks(members)
        issues += renumbered
        numbered.sort(key=lambda kp: kp[0])
        item_meta: list[dict[str, Any]] = []
        for k, p in numbered:
            it, img = p.item, p.image
            ext = PurePosixPath(img.grid_path).suffix
            grid = it.grid_path if it.grid_path and it.grid_path not in taken_paths else None
            if grid is None or PurePosixPath(grid).suffix.lower() != ext.lower():
                grid = f"grids/{safe_name(task)}/{episode_id}/{k}{ext}"
                n = 1
                while grid in taken_paths:
                    grid, n = f"grids/{safe_name(task)}/{episode_id}/{k}-{n}{ext}", n + 1
            taken_paths.add(grid)
            final = _move(tmp, img, grid)
            images_bytes += final.size_bytes
            qa_id = it.qa_id or it.original_id or ids.qa_id(episode_id, k)
            qa.append(QARecord(
                qa_id=qa_id, episode_id=episode_id, task=task,
                seed=it.seed if it.seed is not None else _seed(task, key), subtask=k, question=it.question,
                label=it.label, explanation=it.answer, terse_explanation="Yes." if it.label == "yes" else "No.",
                failure_type=it.failure_type, failure_mode=failure_mode_of(it.failure_type), grid_path=grid,
                camera_order="", shard_id=shard_id, grid_sha256=file_checksum(tmp / grid),
            ))
            item_meta.append({
                "subtask": k, "qa_id": qa_id, "index": it.index, "id": it.original_id, "where": it.where,
                "image": it.image_name, "grid": grid, "thumb": final.thumb_path, "view": final.view_path,
                "width": final.width, "height": final.height, "format": final.format, "original": it.original,
            })
        items_only = [p.item for _, p in numbered]
        ftype = _episode_type(items_only)
        episodes.append(EpisodeRecord(
            episode_id=episode_id, task=task, seed=first.seed if first.seed is not None else _seed(task, key),
            failure_type=ftype, failure_mode=failure_mode_of(ftype), failure_keyframe=None, failed_subtask=None,
            failure_spec=json.dumps({"source": "import", "episode_key": key}, sort_keys=True),
            params=json.dumps({"source": "import", "items": item_meta}, sort_keys=True, ensure_ascii=False),
            source_episode_id=None, success=all(i.label == "yes" for i in items_only),
            num_keyframes=max(k for k, _ in numbered) + 1, num_steps=0, scene="{}", shard_id=shard_id,
            generator_version=GENERATOR_VERSION, sim_seconds=0.0, render_seconds=0.0,
        ))
    return episodes, qa, issues, images_bytes


def _move(tmp: Path, img: PlacedImage, grid: str) -> PlacedImage:
    """Rename a staged grid (and its thumbnail and view) to its final path."""
    moves = [(img.grid_path, grid), (img.thumb_path, thumbnail_path(grid))]
    large = img.view_path != img.grid_path
    if large:
        moves.append((img.view_path, view_path(grid)))
    for src, dst in moves:
        (tmp / dst).parent.mkdir(parents=True, exist_ok=True)
        os.replace(tmp / src, tmp / dst)
    return replace(img, grid_path=grid, thumb_path=thumbnail_path(grid), view_path=view_path(grid) if large else grid)


def _write_shard(tmp: Path, shard_id: str, episodes: list[EpisodeRecord], qa: list[QARecord],
                 issues: Sequence[ImportIssue], source: SourceInfo, start: float) -> None:
    shards = tmp / "shards"
    folder = temporary_shard_folder(shards, shard_id)
    kept_by_type: dict[str, int] = {}
    for e in episodes:
        kept_by_type[e.failure_type] = kept_by_type.get(e.failure_type, 0) + 1
    errors = sum(1 for i in issues if i.severity == "error")
    manifest = {
        "shard_id": shard_id, "source": "import", "format": source.format, "importer_version": IMPORTER_VERSION,
        "planned": source.items, "kept": len(qa), "discarded": 0, "errored": errors,
        "warnings": len(issues) - errors, "episodes": len(episodes), "kept_by_type": kept_by_type,
        "seconds": round(time.perf_counter() - start, 3), "generator_version": GENERATOR_VERSION,
    }
    write_shard(folder, tables={"episodes.parquet": episodes, "qa.parquet": qa}, manifest=manifest,
                errors=(issue.to_error_record() for issue in issues))
    commit_shard(folder, shards / shard_id)


def _write_dataset_json(tmp: Path, source: SourceInfo, shard_id: str, episodes: list[EpisodeRecord],
                        qa: list[QARecord], issues: Sequence[ImportIssue]) -> None:
    errors = sum(1 for i in issues if i.severity == "error")
    meta = {
        "source": "import",
        "has_trajectory": False,
        "name": source.name,
        "generator_version": GENERATOR_VERSION,
        "importer_version": IMPORTER_VERSION,
        "created_at": datetime.now(UTC).isoformat(timespec="seconds"),
        "cameras": [],
        "image_size": None,
        "provenance": {
            "format": source.format,
            "file": str(source.path),
            "sha256": source.sha256,
            "size_bytes": source.size_bytes,
            "images": str(source.images) if source.images is not None else None,
            "options": source.options,
            **source.extra,
        },
        "counts": {"items": source.items, "imported": len(qa), "episodes": len(episodes), "left_out": errors,
                   "warnings": len(issues) - errors},
        "shards": [shard_id],
        "thumbnails": {"path": "<grid folder>/thumbs/<grid stem>.png", "max_side": THUMB_MAX_SIDE, "format": "png"},
        "views": {"path": "<grid folder>/views/<grid file name>", "max_side": VIEW_MAX_SIDE,
                  "only_when_larger": True},
    }
    (tmp / "dataset.json").write_text(json.dumps(meta, indent=2, sort_keys=True, ensure_ascii=False) + "\n",
                                      encoding="utf-8")
