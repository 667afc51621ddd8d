"""The metrics tab: the evaluation table per failure type and per task, with a bar chart.

Reads the store's ``metric`` table (rows of run, metric, scope kind, scope value, value) through
the store's read-only query; shows "No evaluation yet" until an evaluation wrote rows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from explorer.ui import images
from explorer.ui.text import escape_markdown, md_table

if TYPE_CHECKING:
    from explorer.ui.app import ExplorerContext

SCOPES = ("failure_type", "task")  # the tables shown, in order
OVERALL = ("all", "overall", "dataset")


def metric_rows(store: Any) -> list[dict[str, Any]]:
    """Every metric row with its run's name (empty when the table is empty)."""
    result = store.sql(
        "SELECT m.run_id, coalesce(r.name, m.run_id) AS run_name, m.metric, m.scope_kind, m.scope_value, m.value "
        "FROM metric m LEFT JOIN prediction_run r USING (run_id) ORDER BY r.created_at DESC NULLS LAST, m.run_id")
    return result.dicts()


def pivot(rows: list[dict[str, Any]], run_id: str, scope: str) -> tuple[list[str], list[str], dict[tuple[str, str], float]]:
    """(scope values, metric names, {(value, metric): number}) of one run and scope kind."""
    values: list[str] = []
    metrics: list[str] = []
    cells: dict[tuple[str, str], float] = {}
    for r in rows:
        if r["run_id"] != run_id or r["scope_kind"] != scope:
            continue
        v, m = str(r["scope_value"]), str(r["metric"])
        if v not in values:
            values.append(v)
        if m not in metrics:
            metrics.append(m)
        cells[(v, m)] = float(r["value"]) if r["value"] is not None else float("nan")
    return sorted(values), metrics, cells


class MetricsPanel:
    """The metrics tab of one browser tab; :meth:`refresh` rereads the store."""

    def __init__(self, gui: Any, ctx: ExplorerContext) -> None:
        self.gui, self.ctx = gui, ctx
        self.run = gui.add_dropdown("Evaluated run", ("(none)",), initial_value="(none)")
        self.run.on_update(lambda _e: self._render())
        self.refresh_button = gui.add_button("Reload metrics", color="gray")
        self.refresh_button.on_click(lambda _e: self.refresh())
        self.overall = gui.add_markdown("No evaluation yet: run `failatlas eval` (or `failatlas demo`).")
        self.chart = gui.add_image(images.placeholder("no evaluation yet", (480, 80)), label="By failure type",
                                   format="png", visible=False)
        self.tables = {scope: gui.add_markdown("") for scope in SCOPES}
        self.rows: list[dict[str, Any]] = []
        self._runs: dict[str, str] = {}
        self.refresh()

    def refresh(self) -> None:
        """Reread the metric rows and redraw."""
        self.rows = metric_rows(self.ctx.store)
        runs: dict[str, str] = {}
        for r in self.rows:
            runs.setdefault(f"{r['run_name']} ({r['run_id'][:8]})", r["run_id"])
        self._runs = runs
        options = tuple(runs) or ("(none)",)
        current = self.run.value
        self.run.options = options
        self.run.value = current if current in options else options[0]
        self._render()

    def _render(self) -> None:
        run_id = self._runs.get(self.run.value)
        if run_id is None:
            self.overall.content = "No evaluation yet: run `failatlas eval` (or `failatlas demo`)."
            self.chart.visible = False
            for md in self.tables.values():
                md.content = ""
            return
        overall = [r for r in self.rows if r["run_id"] == run_id and str(r["scope_kind"]) in OVERALL]
        self.overall.content = "**Overall** " + " · ".join(
            f"{escape_markdown(r['metric'])} **{r['value']:.3f}**" for r in overall if r["value"] is not None) if overall else ""
        for scope, md in self.tables.items():
            values, metrics, cells = pivot(self.rows, run_id, scope)
            body = md_table([scope, *metrics], [[v, *[f"{cells[(v, m)]:.3f}" if (v, m) in cells else "" for m in metrics]]
                                                 for v in values])
            md.content = f"**By {scope.replace('_', ' ')}**\n\n{body}" if body else ""
        values, metrics, cells = pivot(self.rows, run_id, "failure_type")
        if values and metrics:
            shown = metrics[:3]
            series = {m: [cells.get((v, m)) for v in values] for m in shown}
            top = max([1.0, *[x for s in series.values() for x in s if x is not None]])
            self.chart.image = images.bar_chart(values, series, title=f"{self.run.value}: by failure type",
                                                width=560, value_range=(0.0, top))
            self.chart.visible = True
        else:
            self.chart.visible = False
