"""The dataset folder's format: what generation, import and the store agree on (no simulator imports)."""

from __future__ import annotations

from failgen_core.dataset.shards import (
    ERRORS_FILE,
    MANIFEST_FILE,
    SHARD_FILES,
    ShardFormatError,
    commit_shard,
    is_complete,
    is_shard_folder_name,
    read_manifest,
    read_shard_table,
    temporary_shard_folder,
    write_shard,
)

__all__ = ["ERRORS_FILE", "MANIFEST_FILE", "SHARD_FILES", "ShardFormatError", "commit_shard", "is_complete",
           "is_shard_folder_name", "read_manifest", "read_shard_table", "temporary_shard_folder", "write_shard"]
