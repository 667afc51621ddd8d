"""QA items: the store's curated QA pairs as typed records, Arrow tables or DataFrames.

This is the public way to read QA pairs *for use* (evaluation, exports, notebooks), as opposed to
the browser's keyset pages. Every item carries the effective values (:mod:`store.effective`);
rejected pairs are left out unless asked for. Items come in ``qa_id`` order.

Example::

    with Store.open(root / "store.duckdb", root=root) as st:
        for item in st.items(split="aha", part="test"):
            predict(item.image_path, item.question)
        frame = st.items_to_pandas(QAFilter(task="pick_cube"), split="aha")
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pyarrow as pa

from store.effective import effective_sql
from store.errors import FilterError, StoreError
from store.paths import PathResolver
from store.queries import QAFilter, build_filter

if TYPE_CHECKING:
    import pandas as pd

    from store.protocols import StoreLike

_EFF = effective_sql("q")

# (column, SQL expression, Arrow type) of an item table, in order.
_COLUMNS: tuple[tuple[str, str, pa.DataType], ...] = (
    ("qa_id", "q.qa_id", pa.string()),
    ("episode_id", "q.episode_id", pa.string()),
    ("task", "q.task", pa.string()),
    ("seed", "q.seed", pa.int64()),
    ("subtask", "q.subtask", pa.int64()),
    ("question", "q.question", pa.string()),
    ("label", _EFF.label, pa.string()),
    ("failure_type", _EFF.failure_type, pa.string()),
    ("explanation", _EFF.explanation, pa.string()),
    ("failure_mode", _EFF.failure_mode, pa.string()),
    ("review_status", _EFF.review_status, pa.string()),
    ("revision", _EFF.revision, pa.int64()),
    ("grid_path", "q.grid_path", pa.string()),
    ("camera_order", "q.camera_order", pa.string()),
    ("failure_keyframe", "q.failure_keyframe", pa.int64()),
    ("original_label", "q.label", pa.string()),
    ("original_failure_type", "q.failure_type", pa.string()),
    ("original_explanation", "q.explanation", pa.string()),
    ("split", "NULL::VARCHAR", pa.string()),
    ("part", "NULL::VARCHAR", pa.string()),
    ("grid_sha256", "q.grid_sha256", pa.string()),
)
ITEM_COLUMNS: tuple[str, ...] = tuple(c[0] for c in _COLUMNS)
ITEM_SCHEMA = pa.schema([(name, arrow_type) for name, _, arrow_type in _COLUMNS])


@dataclass(frozen=True)
class QAItem:
    """One curated QA pair (effective values: corrections applied)."""

    qa_id: str
    episode_id: str
    task: str
    seed: int
    subtask: int  # sub-task index k
    question: str  # as generated (starts with "<image>\n")
    label: str  # effective "yes" / "no"
    failure_type: str  # effective failure type ("none" for nominal)
    explanation: str  # effective answer text
    failure_mode: str  # AHA mode of the effective failure type
    review_status: str  # unreviewed / accepted / corrected / rejected
    revision: int  # the pair's annotation revision (0 when never touched)
    grid_path: str  # dataset-relative grid image path
    camera_order: str  # grid rows, top to bottom (comma-separated camera names)
    failure_keyframe: int | None  # the episode's injected failure keyframe (None for nominal)
    original_label: str  # the generator's values
    original_failure_type: str
    original_explanation: str
    split: str | None  # split name when selected by split, else None
    part: str | None  # "train" / "val" / "test" when selected by split, else None
    grid_sha256: str | None  # checksum of the grid recorded by its writer (store.integrity); None when not recorded
    image_path: Path | None  # absolute grid path inside the dataset root; None when the path escapes it


def _merge_filter(flt: QAFilter | None, split: str | None, part: str | tuple[str, ...] | None) -> QAFilter:
    flt = flt or QAFilter()
    if split is not None:
        if flt.split is not None and flt.split != split:
            raise FilterError(f"split {split!r} given twice with different values (filter has {flt.split!r})")
        flt = flt.replace(split=split)
    if part is not None:
        if flt.split is None:
            raise FilterError("part needs split (the split whose part to read)")
        flt = flt.replace(split_part=part)
    return flt


def items_table(cur: Any, flt: QAFilter | None = None, *, split: str | None = None,
                part: str | tuple[str, ...] | None = None, include_rejected: bool = False,
                after_qa_id: str | None = None, limit: int | None = None) -> pa.Table:
    """The items matching a filter as an Arrow table (:data:`ITEM_SCHEMA`), ordered by qa_id.

    Args:
        cur: a store cursor.
        flt: a browse filter (None: every pair).
        split: shorthand for ``flt.split``; its latest version unless the filter names one.
        part: shorthand for ``flt.split_part`` (needs a split).
        include_rejected: keep rejected pairs (left out by default, as exports do).
        after_qa_id: only pairs with a larger qa_id (keyset batches).
        limit: at most this many rows.

    Raises:
        StoreError: ``part`` without a split, or two different splits.
    """
    flt = _merge_filter(flt, split, part)
    parts = build_filter(cur, flt)
    select = []
    for name, expr, _ in _COLUMNS:
        if name == "split" and parts.split is not None:
            expr = "sa.name"
        elif name == "part" and parts.split is not None:
            expr = "sa.part"
        select.append(f"{expr} AS {name}")
    where = [parts.condition]
    params = list(parts.params)
    if not include_rejected:
        where.append(_EFF.included)
    if after_qa_id is not None:
        where.append("q.qa_id > ?")
        params.append(after_qa_id)
    sql = f"SELECT {', '.join(select)} {parts.from_sql} WHERE {' AND '.join(where)} ORDER BY q.qa_id"
    if limit is not None:
        sql += " LIMIT ?"
        params.append(int(limit))
    table = cur.sql(sql, params=params).to_arrow_table()
    return table.cast(ITEM_SCHEMA)


def _to_items(table: pa.Table, resolve: PathResolver) -> list[QAItem]:
    out = []
    for row in table.to_pylist():
        try:
            image: Path | None = resolve(row["grid_path"])
        except ValueError:  # PathEscapeError: the path escapes the dataset root
            image = None
        out.append(QAItem(**row, image_path=image))
    return out


def iter_items(store: StoreLike, flt: QAFilter | None = None, *, split: str | None = None,
               part: str | tuple[str, ...] | None = None, include_rejected: bool = False,
               batch_size: int = 10_000) -> Iterator[QAItem]:
    """Iterate the items matching a filter in qa_id order, fetched in keyset batches.

    Each batch is read under the store's lock and fully fetched, so other requests (UI callbacks)
    run between batches; a save landing between two batches shows in the later one.
    """
    if batch_size < 1:
        raise FilterError(f"batch_size must be >= 1, got {batch_size}")
    flt = _merge_filter(flt, split, part)
    resolve = PathResolver(store.root)
    after: str | None = None
    while True:
        with store.cursor() as cur:
            table = items_table(cur, flt, include_rejected=include_rejected, after_qa_id=after, limit=batch_size)
        if table.num_rows == 0:
            return
        yield from _to_items(table, resolve)
        if table.num_rows < batch_size:
            return
        after = table.column("qa_id")[-1].as_py()


def items_to_pandas(store: StoreLike, flt: QAFilter | None = None, *, split: str | None = None,
                    part: str | tuple[str, ...] | None = None, include_rejected: bool = False) -> pd.DataFrame:
    """The items as a pandas DataFrame (one row per item, the :class:`QAItem` fields as columns).

    ``image_path`` holds absolute path strings (None where a path escapes the dataset root).

    Raises:
        StoreError: pandas is not installed.
    """
    try:
        import pandas  # noqa: F401
    except ImportError:
        raise StoreError("items_to_pandas needs pandas: pip install pandas") from None
    with store.cursor() as cur:
        table = items_table(cur, flt, split=split, part=part, include_rejected=include_rejected)
    resolve = PathResolver(store.root)
    images: list[str | None] = []
    for rel in table.column("grid_path").to_pylist():
        try:
            images.append(str(resolve(rel)))
        except ValueError:
            images.append(None)
    frame = table.append_column("image_path", pa.array(images, pa.string())).to_pandas()
    assert list(frame.columns) == [f.name for f in fields(QAItem)]
    return frame


__all__ = ["ITEM_COLUMNS", "ITEM_SCHEMA", "QAItem", "items_table", "items_to_pandas", "iter_items"]
