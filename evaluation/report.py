"""Reading stored metrics back, and writing a run's Markdown report and bar chart.

:func:`load_metrics` is what the explorer UI shows: one row per scope (overall, failure type, task,
...) with one column per metric. :func:`write_report` writes ``<store folder>/reports/<run>.md`` and
``<run>.png`` (mean binary success, AHA ROUGE-L and failure-type accuracy per failure type), with the
references (always "No", always "Yes", majority label) beside each figure.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from store import Store

__all__ = ["MetricsTable", "format_table", "load_metrics", "write_report"]

TABLE_METRICS = ("binary", "rouge_l", "rouge_l_plain", "cosine", "failure_type_acc", "judge")


@dataclass(frozen=True)
class MetricsTable:
    """Stored aggregates of one run as rows per scope."""

    run: str
    metrics: tuple[str, ...]  # columns present
    rows: list[dict[str, Any]]  # {"scope_kind", "scope_value", "n", <metric>: value or None, "refs": {...}}
    # Each row's "refs" maps a reference (always_no, always_yes, majority) to its values of the
    # same metrics on the same items (evaluation.metrics.reference_rows); {} for older runs.

    def scope(self, kind: str) -> list[dict[str, Any]]:
        """The rows of one scope kind ("overall", "failure_type", "failure_mode", "task", "split_part")."""
        return [r for r in self.rows if r["scope_kind"] == kind]


def load_metrics(store: Store, run: str) -> MetricsTable:
    """The stored aggregates of run ``run`` (name or id); empty rows when it was never evaluated.

    Raises:
        ValueError: no such run.
    """
    info = store.prediction_run(run)
    if info is None:
        raise ValueError(f"no prediction run {run!r}")
    table: dict[tuple[str, str], dict[str, Any]] = {}
    present: list[str] = []
    refs: list[Any] = []
    for r in store.metrics(info.run_id):
        if r.scope_kind.startswith("ref:"):
            refs.append(r)
            continue
        row = table.setdefault((r.scope_kind, r.scope_value),
                               {"scope_kind": r.scope_kind, "scope_value": r.scope_value, "n": 0})
        row[r.metric] = r.value
        row[f"n_{r.metric}"] = r.n  # items with this score (failure_type_acc: failed sub-tasks only)
        if r.metric == "binary" or not row["n"]:
            row["n"] = r.n
        if r.metric not in present:
            present.append(r.metric)
    for row in table.values():
        row["refs"] = {}
    for r in refs:  # ref:<name>:<kind>
        _, name, kind = r.scope_kind.split(":", 2)
        base = table.get((kind, r.scope_value))
        if base is not None:
            base["refs"].setdefault(name, {})[r.metric] = r.value
    order = {"overall": 0, "decisive": 1, "failure_type": 2, "failure_mode": 3, "task": 4, "split_part": 5}
    rows = sorted(table.values(), key=lambda r: (order.get(r["scope_kind"], 9), r["scope_value"]))
    metrics = tuple(m for m in TABLE_METRICS if m in present)
    return MetricsTable(run=info.name, metrics=metrics, rows=rows)


def _fmt(value: Any) -> str:
    return "-" if value is None else f"{value:.3f}"


def _columns(table: MetricsTable) -> list[str]:
    cols = list(table.metrics)
    if "failure_type_acc" in cols:  # scored on the failed sub-tasks only: show how many
        cols.insert(cols.index("failure_type_acc") + 1, "n_failure_type_acc")
    return cols


def _cell(row: dict[str, Any], column: str) -> str:
    value = row.get(column)
    if column.startswith("n_"):
        return "0" if value is None else str(value)
    return _fmt(value)


REFERENCE_NAMES = {"always_no": 'always "No"', "always_yes": 'always "Yes"', "majority": "majority label"}
_REF_SCOPES = ("overall", "decisive")  # scopes whose references get a line of their own


def _ref_binary(row: dict[str, Any]) -> str:
    """The binary success of always-No / always-Yes / majority on the row's items, e.g. "0.79/0.21/0.79"."""
    values = [row["refs"].get(name, {}).get("binary") for name in REFERENCE_NAMES]
    return "-" if all(v is None for v in values) else "/".join(_fmt(v) for v in values)


def format_table(table: MetricsTable,
                 kinds: tuple[str, ...] = ("overall", "decisive", "failure_type", "task")) -> str:
    """A plain-text table of the chosen scopes, the references beside the figures.

    Under the overall and decisive rows, one line per reference (same metrics, same items); every
    row ends with the binary success of always "No" / always "Yes" / the majority label.
    """
    cols = _columns(table)
    with_refs = any(r.get("refs") for r in table.rows)
    header = ["scope", "value", "n", *cols, *(["binary No/Yes/maj"] if with_refs else [])]
    lines = [header]
    for kind in kinds:
        for r in table.scope(kind):
            lines.append([kind, r["scope_value"], str(r["n"]), *(_cell(r, c) for c in cols),
                          *([_ref_binary(r)] if with_refs else [])])
            if kind in _REF_SCOPES:
                for name, title in REFERENCE_NAMES.items():
                    if name in r.get("refs", {}):
                        ref = {**r["refs"][name], "n_failure_type_acc": r.get("n_failure_type_acc")}
                        lines.append(["  ref", title, "", *(_cell(ref, c) for c in cols), *([""] if with_refs else [])])
    widths = [max(len(row[i]) for row in lines) for i in range(len(header))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in lines)


def _markdown(table: MetricsTable, info: dict[str, Any]) -> str:
    out = [f"# Evaluation of run `{table.run}`", ""]
    for key, value in info.items():
        out.append(f"- {key}: {value}")
    for kind, title in (("overall", "Overall"), ("decisive", "Decisive items"), ("failure_type", "Per failure type"),
                        ("failure_mode", "Per failure mode"), ("task", "Per task"), ("split_part", "Per split part")):
        rows = table.scope(kind)
        if not rows:
            continue
        cols = _columns(table)
        out += ["", f"## {title}", "", "| " + " | ".join(["scope", "n", *cols, "binary No/Yes/maj"]) + " |",
                "|" + "---|" * (3 + len(cols))]
        for r in rows:
            out.append("| " + " | ".join([r["scope_value"], str(r["n"]), *(_cell(r, c) for c in cols),
                                          _ref_binary(r)]) + " |")
            if kind in _REF_SCOPES:
                for name, ref_title in REFERENCE_NAMES.items():
                    if name in r["refs"]:
                        ref = {**r["refs"][name], "n_failure_type_acc": r.get("n_failure_type_acc")}
                        out.append("| " + " | ".join([f"ref: {ref_title}", "", *(_cell(ref, c) for c in cols), ""])
                                   + " |")
    out += ["", "References answer every item without looking at it: always \"No\", always \"Yes\", or the "
            "items' majority label, with the constant texts named in the settings; a figure means something "
            "where it beats them. Decisive items are the \"Yes\" pairs and each failure's first failed sub-task "
            "(the pairs after an earlier failure, \"No\" by construction, are left out).",
            "", "failure_type_acc is scored on the failed sub-tasks only (their answers name the failure type); "
            "n_failure_type_acc counts them.", "", "Cosine similarity is lenient (a wrong verdict with similar words scores high): read it next to "
            "binary success."]
    return "\n".join(out) + "\n"


def _chart(table: MetricsTable, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table.scope("failure_type")
    metrics = [m for m in ("binary", "rouge_l", "failure_type_acc") if m in table.metrics]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * len(rows) + 2), 4.0), dpi=100)
    width = 0.8 / max(len(metrics), 1)
    for i, metric in enumerate(metrics):
        values = [r.get(metric) if r.get(metric) is not None else 0.0 for r in rows]
        ax.bar([j + i * width for j in range(len(rows))], values, width=width, label=metric)
    ax.set_xticks([j + width * (len(metrics) - 1) / 2 for j in range(len(rows))])
    ax.set_xticklabels([r["scope_value"] for r in rows], rotation=40, ha="right", fontsize=8)
    ax.set_ylim(0, 1)
    ax.set_ylabel("mean score")
    ax.set_title(f"run {table.run}: per failure type")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_report(store: Store, run: str, *, info: dict[str, Any] | None = None) -> tuple[Path, Path]:
    """Write ``reports/<run>.md`` and ``reports/<run>.png`` next to the store; returns both paths."""
    table = load_metrics(store, run)
    folder = store.path.parent / "reports"
    folder.mkdir(parents=True, exist_ok=True)
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", table.run) or "run"
    md, png = folder / f"{stem}.md", folder / f"{stem}.png"
    md.write_text(_markdown(table, info or {}), encoding="utf-8")
    _chart(table, png)
    return md, png
