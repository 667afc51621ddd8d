"""How often a batch's annotators agree, where they disagree, and whether a reviewer settled it.

An annotator's *version* of a pair in a batch is their last ``edit``, ``annotate`` or ``accept``
event on it after the batch was made (:data:`VERSION_ACTIONS`; the values that event left). The
figures are over the pairs with at least two versions:

- per pair of annotators, on the pairs both gave a version of: Cohen's kappa
  (:func:`sklearn.metrics.cohen_kappa_score`), Krippendorff's alpha (the ``krippendorff``
  package, nominal level) and the share of equal values, on the label and on the failure type;
  the mean ROUGE-L F1 (:func:`evaluation.metrics.rouge.rouge_l_f1`) between their explanations;
- overall: Krippendorff's alpha over every annotator at once (missing versions allowed), and as
  kappa Cohen's for two annotators, the mean of the pairwise ones (Light's kappa) for more;
- per annotator: pairs assigned, versions given, and the median time per pair (the time since
  their previous event in the batch).

A statistic that is undefined on the data (every value the same: kappa is 0/0, alpha needs two
values) is reported as null.

A *disagreement* is a pair whose versions differ in label or failure type. It is *adjudicated*
when an ``adjudicate`` event on it follows every version; exports can require that
(:func:`unsettled_ids`, ``export --require adjudicated``).
"""

from __future__ import annotations

import math
import statistics
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime
from itertools import combinations
from pathlib import Path
from typing import Any

from annotations.assignments import AssignmentError, get_batch
from store.protocols import StoreLike

__all__ = ["VERSION_ACTIONS", "Disagreement", "Version", "batch_agreement", "disagreements", "summary",
           "unsettled_ids", "version_of", "versions", "write_report"]

VERSION_ACTIONS: tuple[str, ...] = ("edit", "annotate", "accept")


@dataclass(frozen=True)
class Version:
    """One annotator's version of one pair in one batch."""

    batch: str
    qa_id: str
    user: str
    label: str
    failure_type: str
    explanation: str
    event_id: int
    created_at: datetime

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {"user": self.user, "label": self.label, "failure_type": self.failure_type,
                "explanation": self.explanation, "event_id": self.event_id, "created_at": self.created_at.isoformat()}


@dataclass(frozen=True)
class Disagreement:
    """A pair whose annotators' versions differ in label or failure type."""

    batch: str
    qa_id: str
    versions: tuple[Version, ...]
    adjudicated: bool
    differs_in: tuple[str, ...]  # "label", "failure_type"

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {"batch": self.batch, "qa_id": self.qa_id, "adjudicated": self.adjudicated,
                "differs_in": list(self.differs_in), "versions": [v.to_json() for v in self.versions]}


def versions(store: StoreLike, batch: str) -> dict[str, dict[str, Version]]:
    """Every version of the batch: qa_id -> user -> :class:`Version` (assigned users' events only)."""
    b = get_batch(store, batch)
    marks = ", ".join("?" * len(VERSION_ACTIONS))
    with store.cursor() as cur:
        rows = cur.execute(
            f"""SELECT e.qa_id, e.author, e.new_label, e.new_failure_type, e.new_explanation, e.event_id, e.created_at
                FROM annotation_event e JOIN assignment a
                  ON a.batch = ? AND a.qa_id = e.qa_id AND a.user_name = e.author
                WHERE e.event_id > ? AND e.action IN ({marks})
                QUALIFY row_number() OVER (PARTITION BY e.qa_id, e.author ORDER BY e.event_id DESC) = 1
                ORDER BY e.qa_id, e.author""",
            [batch, b.after_event, *VERSION_ACTIONS]).fetchall()
    out: dict[str, dict[str, Version]] = {}
    for qa_id, user, label, ftype, text, event_id, created in rows:
        out.setdefault(qa_id, {})[user] = Version(batch, qa_id, user, label, ftype, text or "", int(event_id), created)
    return out


def _adjudications(store: StoreLike, batch: str) -> dict[str, int]:
    """qa_id -> the event id of its last adjudication after the batch was made."""
    b = get_batch(store, batch)
    with store.cursor() as cur:
        rows = cur.execute(
            """SELECT e.qa_id, max(e.event_id) FROM annotation_event e
               WHERE e.action = 'adjudicate' AND e.event_id > ?
                 AND e.qa_id IN (SELECT qa_id FROM assignment WHERE batch = ?) GROUP BY 1""",
            [b.after_event, batch]).fetchall()
    return {str(q): int(e) for q, e in rows}


def disagreements(store: StoreLike, batch: str) -> list[Disagreement]:
    """The batch's pairs whose versions differ in label or failure type, by qa_id."""
    settled = _adjudications(store, batch)
    out = []
    for qa_id, by_user in sorted(versions(store, batch).items()):
        vs = tuple(by_user[u] for u in sorted(by_user))
        differs = tuple(name for name in ("label", "failure_type") if len({getattr(v, name) for v in vs}) > 1)
        if len(vs) >= 2 and differs:
            adjudicated = settled.get(qa_id, 0) > max(v.event_id for v in vs)
            out.append(Disagreement(batch, qa_id, vs, adjudicated, differs))
    return out


def version_of(store: StoreLike, qa_id: str, user: str, *, batch: str | None = None) -> Version:
    """``user``'s version of ``qa_id`` in ``batch`` (the newest batch holding one when None).

    Raises:
        AssignmentError: The user gave no version of the pair there.
    """
    if batch is None:
        with store.cursor() as cur:
            names = [r[0] for r in cur.execute(
                "SELECT b.name FROM assignment_batch b JOIN assignment a ON a.batch = b.name "
                "WHERE a.qa_id = ? AND a.user_name = ? ORDER BY b.created_at DESC, b.name DESC",
                [qa_id, user]).fetchall()]
    else:
        names = [batch]
    for name in names:
        found = versions(store, name).get(qa_id, {}).get(user)
        if found is not None:
            return found
    where = f"batch {batch!r}" if batch else "any batch"
    raise AssignmentError(f"{user} gave no version of QA pair {qa_id} in {where}; "
                          f"`failatlas adjudicate ROOT --batch B --list` shows the versions")


def unsettled_ids(store: StoreLike) -> set[str]:
    """Pairs that, in some batch, are a disagreement not adjudicated."""
    with store.cursor() as cur:
        names = [r[0] for r in cur.execute("SELECT name FROM assignment_batch ORDER BY name").fetchall()]
    return {d.qa_id for name in names for d in disagreements(store, name) if not d.adjudicated}


# ------------------------------------------------------------------------------------ statistics

def _none_if_nan(x: float | None) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else float(x)


def _kappa(a: Sequence[str], b: Sequence[str]) -> float | None:
    from sklearn.metrics import cohen_kappa_score

    if not a:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 0/0 when both raters used one category: reported as null
        return _none_if_nan(float(cohen_kappa_score(list(a), list(b))))


def _alpha(rows: Sequence[Sequence[str | None]]) -> float | None:
    """Krippendorff's alpha (nominal) of a raters x items table (None: no version)."""
    import krippendorff
    import numpy as np

    codes: dict[str, int] = {}
    data = np.array([[np.nan if v is None else codes.setdefault(v, len(codes)) for v in row] for row in rows],
                    dtype=float)
    if len(codes) < 2 or data.shape[1] == 0:
        return None  # one value everywhere: alpha is undefined
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return _none_if_nan(float(krippendorff.alpha(reliability_data=data, level_of_measurement="nominal")))
        except (ValueError, ZeroDivisionError):
            return None


def _share_equal(a: Sequence[str], b: Sequence[str]) -> float | None:
    return sum(x == y for x, y in zip(a, b, strict=True)) / len(a) if a else None


def _rouge(a: Sequence[str], b: Sequence[str]) -> float | None:
    from evaluation.metrics.rouge import rouge_l_f1

    return statistics.fmean(rouge_l_f1(x, y) for x, y in zip(a, b, strict=True)) if a else None


def _seconds_per_pair(store: StoreLike, batch: str, user: str, after_event: int) -> float | None:
    with store.cursor() as cur:
        times = [r[0] for r in cur.execute(
            "SELECT e.created_at FROM annotation_event e JOIN assignment a "
            "ON a.batch = ? AND a.qa_id = e.qa_id AND a.user_name = e.author "
            "WHERE e.author = ? AND e.event_id > ? ORDER BY e.created_at, e.event_id",
            [batch, user, after_event]).fetchall()]
    gaps = [(b - a).total_seconds() for a, b in zip(times, times[1:], strict=False)]
    return float(statistics.median(gaps)) if gaps else None


def batch_agreement(store: StoreLike, batch: str) -> dict[str, Any]:
    """The agreement figures of a batch (see the module doc) as a JSON-ready dict.

    Keys: ``batch``, ``annotators``, ``items`` (pairs with two or more versions), ``label`` and
    ``failure_type`` (``kappa``, ``alpha``, ``agreement``), ``explanation`` (``rouge_l``),
    ``pairs`` (one entry per pair of annotators), ``per_annotator``, ``disagreements``,
    ``adjudicated``.
    """
    b = get_batch(store, batch)
    vers = versions(store, batch)
    users = list(b.users)
    multi = {q: by for q, by in vers.items() if len(by) >= 2}
    items = sorted(multi)
    pairs = []
    for u, w in combinations(users, 2):
        both = [q for q in items if u in multi[q] and w in multi[q]]
        entry: dict[str, Any] = {"annotators": [u, w], "n": len(both)}
        for name in ("label", "failure_type"):
            a = [getattr(multi[q][u], name) for q in both]
            c = [getattr(multi[q][w], name) for q in both]
            entry[name] = {"kappa": _kappa(a, c), "alpha": _alpha([a, c]), "agreement": _share_equal(a, c)}
        entry["explanation"] = {"rouge_l": _rouge([multi[q][u].explanation for q in both],
                                                  [multi[q][w].explanation for q in both])}
        pairs.append(entry)
    out: dict[str, Any] = {"batch": batch, "annotators": users, "items": len(items), "pairs": pairs}
    for name in ("label", "failure_type"):
        table = [[getattr(multi[q][u], name) if u in multi[q] else None for q in items] for u in users]
        kappas = [p[name]["kappa"] for p in pairs if p["n"]]
        shares = [p[name]["agreement"] for p in pairs if p["n"]]
        if len(users) == 2:
            kappa = pairs[0][name]["kappa"] if pairs else None
        else:
            kappa = statistics.fmean(kappas) if kappas and None not in kappas else None
        out[name] = {"kappa": kappa, "alpha": _alpha(table),
                     "agreement": statistics.fmean(shares) if shares and None not in shares else None,
                     "n": len(items), "kappa_kind": "cohen" if len(users) == 2 else "light (mean pairwise cohen)"}
    rouges = [p["explanation"]["rouge_l"] for p in pairs if p["explanation"]["rouge_l"] is not None]
    out["explanation"] = {"rouge_l": statistics.fmean(rouges) if rouges else None}
    out["per_annotator"] = {
        u: {"assigned": b.per_user.get(u, 0), "versions": sum(1 for by in vers.values() if u in by),
            "median_seconds_per_pair": _seconds_per_pair(store, batch, u, b.after_event)}
        for u in users
    }
    found = disagreements(store, batch)
    out["disagreements"] = len(found)
    out["adjudicated"] = sum(1 for d in found if d.adjudicated)
    return out


def _fmt(x: float | None, digits: int = 3) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


def summary(report: dict[str, Any]) -> str:
    """A few lines for the terminal."""
    lines = [f"batch {report['batch']}: {report['items']} QA pairs with two or more versions, "
             f"{report['disagreements']} disagreement(s), {report['adjudicated']} adjudicated"]
    for name in ("label", "failure_type"):
        f = report[name]
        lines.append(f"  {name:12s} kappa {_fmt(f['kappa'])}  alpha {_fmt(f['alpha'])}  agreement {_fmt(f['agreement'])}")
    lines.append(f"  explanation  ROUGE-L {_fmt(report['explanation']['rouge_l'])}")
    return "\n".join(lines)


def write_report(report: dict[str, Any], path: Path) -> Path:
    """Write the Markdown report of :func:`batch_agreement` to ``path`` (folders made); returns it."""
    lines = [f"# Agreement of batch {report['batch']}", "",
             f"{report['items']} QA pairs with two or more versions; annotators: {', '.join(report['annotators'])}; "
             f"{report['disagreements']} disagreement(s), {report['adjudicated']} adjudicated.", "",
             "Cohen's kappa (scikit-learn) and Krippendorff's alpha (nominal, `krippendorff`); n/a where a "
             "statistic is undefined (one value everywhere).", "",
             "## Overall", "", "| field | kappa | alpha | agreement |", "|---|---|---|---|"]
    for name in ("label", "failure_type"):
        f = report[name]
        lines.append(f"| {name} | {_fmt(f['kappa'])} | {_fmt(f['alpha'])} | {_fmt(f['agreement'])} |")
    lines += ["", f"Explanations: mean ROUGE-L F1 between annotators {_fmt(report['explanation']['rouge_l'])}.", "",
              "## Pairs of annotators", "",
              "| annotators | n | label kappa | label alpha | type kappa | type alpha | ROUGE-L |",
              "|---|---|---|---|---|---|---|"]
    for p in report["pairs"]:
        lines.append(f"| {' / '.join(p['annotators'])} | {p['n']} | {_fmt(p['label']['kappa'])} | "
                     f"{_fmt(p['label']['alpha'])} | {_fmt(p['failure_type']['kappa'])} | "
                     f"{_fmt(p['failure_type']['alpha'])} | {_fmt(p['explanation']['rouge_l'])} |")
    lines += ["", "## Annotators", "", "| annotator | assigned | versions | median s per pair |", "|---|---|---|---|"]
    for user, a in report["per_annotator"].items():
        lines.append(f"| {user} | {a['assigned']} | {a['versions']} | {_fmt(a['median_seconds_per_pair'], 1)} |")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
