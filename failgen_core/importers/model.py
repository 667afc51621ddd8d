"""What importers read and report: source items, located issues, the import report.

An importer (LLaVA JSON, a Hugging Face folder) turns each item of its source into a
:class:`SourceItem` or into an :class:`ImportIssue` of severity ``error`` (the item is left out);
an item imported with a remark gets an issue of severity ``warning``. :mod:`.writer` turns the
items into an ordinary dataset folder (docs/ARCHITECTURE.md, the dataset folder).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from failgen_core.dataset.records import ErrorRecord
from failgen_core.dataset.vocabulary import (
    NOMINAL,
    UNKNOWN,
    answer_word,
    failure_mode_of,  # noqa: F401 (the importers write modes with it)
    named_failure_types,
)
from failgen_core.errors import FailAtlasError

IMPORTER_VERSION = "1"

# Issue kinds, what they mean, and whether the item is left out ("error") or kept ("warning").
ISSUE_KINDS: dict[str, tuple[str, str]] = {
    "bad_item": ("error", "the item is not an object with the expected fields"),
    "non_utf8": ("error", "the item's text is not valid UTF-8"),
    "missing_image": ("error", "the item names no image, or its image file does not exist"),
    "unreadable_image": ("error", "the image cannot be read or decoded"),
    "image_escapes": ("error", "the image path leads outside the images folder"),
    "duplicate_id": ("error", "another item already has this id"),
    "no_human_turn": ("error", "no human turn (no question)"),
    "no_gpt_turn": ("error", "no gpt turn after the question (no answer)"),
    "no_yes_no": ("error", "the answer does not start with yes or no"),
    "several_turns": ("warning", "several turns: the first human/gpt pair is the QA pair, all turns are kept"),
    "pattern_mismatch": ("warning", "the image name does not match the episode pattern: imported as its own episode"),
    "subtask_renumbered": ("warning", "two items claim one sub-task of an episode: the later one was renumbered"),
    "ambiguous_failure_type": ("warning", "the answer names several failure types: recorded as unknown"),
    "label_mismatch": ("warning", "the label column disagrees with the answer's first word: the label column wins"),
    "bad_field": ("warning", "a field has an unusable value and was derived instead"),
}


class DatasetImportError(FailAtlasError, ValueError):
    """An import that cannot run at all (unreadable source, bad options, output folder in the way)."""


@dataclass(frozen=True)
class ImportIssue:
    """A problem with one item of the source, located by index (and id, and file / line / row)."""

    index: int  # position of the item in the source, 0-based
    item_id: str | None  # the item's own id, when it has one
    kind: str  # a key of ISSUE_KINDS
    message: str  # what is wrong, naming the field or path
    where: str = ""  # the source file, with ":line N" or " row N" where that locates the item better

    @property
    def severity(self) -> str:
        """``error`` (the item was left out) or ``warning`` (imported)."""
        return ISSUE_KINDS[self.kind][0]

    def located(self) -> str:
        """One line: ``FILE: item 3 (id 'x'): message``."""
        ident = f" (id {self.item_id!r})" if self.item_id is not None else ""
        prefix = f"{self.where}: " if self.where else ""
        return f"{prefix}item {self.index}{ident}: {self.severity}: {self.message}"

    def to_error_record(self) -> ErrorRecord:
        """The issue as a line of ``errors.jsonl``."""
        return ErrorRecord(spec={"index": self.index, "id": self.item_id, "where": self.where},
                           exception=f"{self.kind}: {self.message}", traceback_tail="",
                           extra={"severity": self.severity, "kind": self.kind, "message": self.located()})


@dataclass(frozen=True)
class SourceItem:
    """One well-formed item of a source, ready to become a QA pair."""

    index: int  # position in the source, 0-based
    where: str  # source file (and line / row)
    original_id: str | None  # the item's id as written (text), None when it had none
    image: Path | bytes  # the image file (resolved, inside the images folder) or its bytes
    image_name: str  # the image as the source names it
    question: str  # the question without the <image> token
    answer: str  # the answer text, exactly as given
    label: str  # "yes" / "no"
    failure_type: str  # a type of failgen_core.dataset.vocabulary, "none" or "unknown"
    task: str  # task name of the episode (the dataset name unless the source says)
    episode_key: str  # items with equal (task, episode_key) form one episode
    subtask_hint: int | str | None = None  # the source's sub-task (a number or a name); None: order of appearance
    qa_id: str | None = None  # None: the original id, else derived from (episode, sub-task)
    episode_id: str | None = None  # None: derived from (task, episode_key)
    seed: int | None = None  # None: derived from the episode key (the split group key)
    grid_path: str | None = None  # preferred grid path inside the dataset (Hugging Face round trip)
    original: dict[str, Any] = field(default_factory=dict)  # what the source said, kept in the episode params


@dataclass(frozen=True)
class SourceInfo:
    """Where an import came from; recorded in ``dataset.json`` as its provenance."""

    format: str  # "llava" or "hf"
    name: str  # dataset name (the task name of its episodes unless the source names tasks)
    path: Path  # the source file or folder
    sha256: str  # of the file; of the sorted (relative path, file sha256) list for a folder
    size_bytes: int
    images: Path | None  # the images folder (LLaVA)
    options: dict[str, Any]  # the options of the import, as given
    items: int  # items in the source, well-formed or not
    extra: dict[str, Any] = field(default_factory=dict)  # format-specific provenance (e.g. an export manifest)


@dataclass(frozen=True)
class ImportReport:
    """What an import wrote."""

    root: Path  # the dataset folder
    shard_id: str
    items: int  # items in the source
    imported: int  # QA pairs written (one per well-formed item)
    episodes: int
    images_bytes: int  # bytes of the grids placed
    issues: tuple[ImportIssue, ...]  # errors and warnings, by item index
    seconds: float

    @property
    def errors(self) -> tuple[ImportIssue, ...]:
        """Issues whose item was left out."""
        return tuple(i for i in self.issues if i.severity == "error")

    @property
    def warnings(self) -> tuple[ImportIssue, ...]:
        """Issues of imported items."""
        return tuple(i for i in self.issues if i.severity == "warning")

    def summary(self) -> str:
        """The one-line summary printed at the end of an import."""
        return (f"imported {self.imported} of {self.items} items as {self.imported} QA pairs in {self.episodes} "
                f"episodes into {self.root} in {self.seconds:.1f} s; {len(self.errors)} items left out, "
                f"{len(self.warnings)} warnings (listed in shards/{self.shard_id}/errors.jsonl)")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready view (``failatlas import ... --json``)."""
        return {
            "root": str(self.root), "shard_id": self.shard_id, "items": self.items, "imported": self.imported,
            "episodes": self.episodes, "images_bytes": self.images_bytes, "seconds": self.seconds,
            "errors": [i.located() for i in self.errors], "warnings": [i.located() for i in self.warnings],
            "counts": {k: sum(1 for i in self.issues if i.kind == k) for k in ISSUE_KINDS},
        }


def classify_answer(answer: str) -> tuple[str, str, set[str]]:
    """(label, failure type, types named) of an answer text.

    The label is the answer's first word (yes / no, any case, with or without a comma; "" when it
    is neither). A "yes" describes a success: failure type ``none``. A "no" gets the one failure
    type its text names, with the patterns ``failatlas check`` uses, else ``unknown`` (also when it
    names several).
    """
    label = answer_word(answer)
    named = named_failure_types(answer, mask_subtasks=True)
    if label == "yes":
        return label, NOMINAL, named
    if len(named) == 1:
        return label, next(iter(named)), named
    return label, UNKNOWN, named


def is_imported(episode: dict[str, Any]) -> bool:
    """Whether an episode row (``episodes.parquet`` / the store's ``episode`` table) was imported.

    Imported episodes have no trajectory, keyframes or objects: a viewer shows their grids and QA
    and says that no 3D replay was recorded.
    """
    try:
        spec = json.loads(episode.get("failure_spec") or "null")
    except ValueError:
        return False
    return isinstance(spec, dict) and spec.get("source") == "import"
