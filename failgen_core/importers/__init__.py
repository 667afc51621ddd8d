"""Importers: dataset folders made from failure data FailAtlas did not generate.

Like the generator, an importer is a producer of dataset folders; ``ingest``
and everything after it read them as they read generated ones. Imported episodes carry no
trajectory (``dataset.json`` says ``"source": "import"`` and ``"has_trajectory": false``).

Public API::

    from failgen_core.importers import import_llava, import_hf

    report = import_llava(Path("aha.json"), images=Path("images"), out=Path("data/aha"))
    print(report.summary())
    for issue in report.errors:
        print(issue.located())
"""

from __future__ import annotations

from failgen_core.importers.hf import import_hf
from failgen_core.importers.images import (
    THUMB_MAX_SIDE,
    VIEW_MAX_SIDE,
    gallery_image,
    legible_image,
    thumbnail_path,
    view_path,
)
from failgen_core.importers.llava import import_llava, strip_image_token
from failgen_core.importers.model import (
    ISSUE_KINDS,
    DatasetImportError,
    ImportIssue,
    ImportReport,
    SourceInfo,
    SourceItem,
    classify_answer,
    is_imported,
)

__all__ = [
    "ISSUE_KINDS",
    "THUMB_MAX_SIDE",
    "VIEW_MAX_SIDE",
    "DatasetImportError",
    "ImportIssue",
    "ImportReport",
    "SourceInfo",
    "SourceItem",
    "classify_answer",
    "gallery_image",
    "import_hf",
    "import_llava",
    "is_imported",
    "legible_image",
    "strip_image_token",
    "thumbnail_path",
    "view_path",
]
