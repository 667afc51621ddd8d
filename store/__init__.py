"""The DuckDB index over a dataset folder.

Public API::

    from store import Store, QAFilter

    with Store.open(root / "store.duckdb", root=root) as st:
        st.ingest(progress=True)
        page = st.page(QAFilter(task="pick_cube", label="no"), limit=50)
        more = st.page(QAFilter(task="pick_cube", label="no"), after_qa_id=page.next_after)
        counts = st.facets(QAFilter(task="pick_cube"))
        detail = st.episode_detail(page.rows[0]["episode_id"])
        for item in st.items(split="aha", part="test"):     # QAItem: effective values, image_path
            ...
        frame = st.items_to_pandas(QAFilter(task="pick_cube"))

One process owns a store at a time (an OS lock for the connection's lifetime); inside it, use
:meth:`Store.cursor` / :meth:`Store.transaction` per request.
"""

from __future__ import annotations

from store.detail import EpisodeDetail
from store.effective import REVIEW_STATUSES
from store.errors import (
    PathEscapeError,
    ReadOnlyQueryError,
    StoreError,
    StoreLockedError,
    StoreNotFoundError,
    StoreVersionError,
)
from store.ingest import IngestReport, ShardFailure, ShardResult
from store.items import QAItem
from store.protocols import StoreLike
from store.queries import Page, QAFilter
from store.schema import SCHEMA_VERSION
from store.store import STORE_FILENAME, SqlResult, Store, default_store_path

__all__ = [
    "REVIEW_STATUSES",
    "SCHEMA_VERSION",
    "STORE_FILENAME",
    "EpisodeDetail",
    "IngestReport",
    "Page",
    "PathEscapeError",
    "QAFilter",
    "QAItem",
    "ReadOnlyQueryError",
    "ShardFailure",
    "ShardResult",
    "SqlResult",
    "Store",
    "StoreError",
    "StoreLike",
    "StoreLockedError",
    "StoreNotFoundError",
    "StoreVersionError",
    "default_store_path",
]
