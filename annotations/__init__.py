"""Curation on top of the store: corrections and review, consistency checks, splits, exports.

Public API::

    from annotations import corrections, checks, splits, exports, jsonl

    with Store.open(root / "store.duckdb", root=root) as st:
        state = corrections.get_label(st, qa_id)
        state = corrections.edit(st, qa_id, author="ana", base_revision=state.revision, label="no")
        corrections.undo(st, qa_id, author="ana", base_revision=state.revision)
        report = checks.run_checks(st)                      # findings stored for the UI
        info = splits.create_split(st, "aha", heldout_tasks=["open_drawer"], val_percent=10)
        exports.export(st, exports.ExportOptions(format="llava", split="aha:train"), out_dir)
        jsonl.import_corrections(st, Path("fixes.jsonl"), author="ana")

Modules: :mod:`annotations.corrections` (events, current labels, conflicts, undo, bulk review),
:mod:`annotations.text` (validation and text limits), :mod:`annotations.jsonl` (corrections as
JSONL), :mod:`annotations.checks` (consistency rules), :mod:`annotations.splits` (leakage-safe
splits), :mod:`annotations.exports` (llava, vqa, parquet, hf) and :mod:`annotations.queries`
(ids matching a browse filter).
"""
