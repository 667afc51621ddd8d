"""Filters, keyset pages, facets, stats, next-unreviewed and episode detail, checked against the shards."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from store import QAFilter, Store
from store.synthetic import write_synthetic_dataset_json, write_synthetic_shard
from tests.store.conftest import put_label


def _shard_rows(st: Store, name: str) -> list[dict[str, Any]]:
    tables = [pq.read_table(p) for p in sorted((st.root / "shards").glob(f"*/{name}"))]
    return pa.concat_tables(tables).to_pylist()


def _ingested_store(root: Path) -> Iterator[Store]:
    """Write 3 synthetic shards x 20 episodes under ``root``; yield the ingested store (240 QA rows), as ``ingested``."""
    write_synthetic_dataset_json(root)
    for i in range(3):
        write_synthetic_shard(root, f"shard-{i:03d}", n_episodes=20, seed=i)
    with Store.open(root / "store.duckdb") as st:
        report = st.ingest()
        assert report.ok and report.rows == 240
        yield st


@pytest.fixture(scope="module")
def ingested_ro(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Store]:
    """The 240-row store, built once for this module's tests that only read it (~0.75 s per build)."""
    yield from _ingested_store(tmp_path_factory.mktemp("queries") / "ds")


@pytest.fixture(scope="module")
def curated(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Store]:
    """The 240-row store plus current labels, a split, a prediction run and findings; its tests only read it."""
    for st in _ingested_store(tmp_path_factory.mktemp("curated") / "ds"):
        yield _curate(st)


def _curate(st: Store) -> Store:
    qa = sorted(_shard_rows(st, "qa.parquet"), key=lambda r: r["qa_id"])
    with st.transaction() as cur:
        # qa 0..9 corrected (label flipped, new explanation), 10..14 accepted, 15..17 rejected.
        for i, row in enumerate(qa[:18]):
            status = "corrected" if i < 10 else "accepted" if i < 15 else "rejected"
            label = ("yes" if row["label"] == "no" else "no") if status == "corrected" else row["label"]
            put_label(cur, row["qa_id"], label=label,
                      failure_type="slip" if status == "corrected" else row["failure_type"],
                      explanation="Corrected: 100%_sure" if status == "corrected" else row["explanation"],
                      status=status, revision=i + 1)
        episodes = sorted({r["episode_id"] for r in qa})
        cur.execute("INSERT INTO split VALUES ('main', 1, now()::TIMESTAMP, '{}'), ('main', 2, now()::TIMESTAMP, '{}')")
        for version in (1, 2):
            for i, ep in enumerate(episodes):
                part = ("train", "val", "test")[(i + version) % 3]
                cur.execute("INSERT INTO split_assignment VALUES ('main', ?, ?, ?)", [version, ep, part])
        cur.execute("INSERT INTO prediction_run (run_id, name, model, created_at, settings) VALUES ('run1', 'first', 'llava', now()::TIMESTAMP, '{}')")
        for i, row in enumerate(qa[:100]):
            cur.execute("INSERT INTO prediction (run_id, qa_id, text, label, correct) VALUES ('run1', ?, 'Yes.', 'yes', ?)", [row["qa_id"], i % 3 != 0])
        for run, ids in ((1, qa[:5]), (2, qa[5:8])):
            for row in ids:
                cur.execute("INSERT INTO finding VALUES (?, 'yes_after_failure', ?, 'msg', now()::TIMESTAMP)",
                            [run, row["qa_id"]])
    st.test_qa = qa  # type: ignore[attr-defined]
    st.test_episodes = episodes  # type: ignore[attr-defined]
    return st


def _all(st: Store, flt: QAFilter, limit: int = 7) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    after = None
    while True:
        page = st.page(flt, after_qa_id=after, limit=limit)
        rows += page.rows
        if page.next_after is None:
            return rows
        assert len(page.rows) == limit
        after = page.next_after


def test_keyset_pages_cover_everything_once_in_order(ingested_ro: Store) -> None:
    rows = _all(ingested_ro, QAFilter(), limit=13)
    ids = [r["qa_id"] for r in rows]
    assert ids == sorted(r["qa_id"] for r in _shard_rows(ingested_ro, "qa.parquet"))
    assert len(set(ids)) == 240


def test_generator_filters_match_the_shards(ingested_ro: Store) -> None:
    qa = _shard_rows(ingested_ro, "qa.parquet")
    episodes = {r["episode_id"]: r for r in _shard_rows(ingested_ro, "episodes.parquet")}
    task = qa[0]["task"]
    cases = [
        (QAFilter(task=task), lambda r: r["task"] == task),
        (QAFilter(task=[task, "lift_lid"]), lambda r: r["task"] in (task, "lift_lid")),
        (QAFilter(failure_type="slip"), lambda r: r["failure_type"] == "slip"),
        (QAFilter(failure_mode="translation", label="no"), lambda r: r["failure_mode"] == "translation" and r["label"] == "no"),
        (QAFilter(keyframe=1), lambda r: episodes[r["episode_id"]]["failure_keyframe"] == 1),
        (QAFilter(subtask=2, label="yes"), lambda r: r["subtask"] == 2 and r["label"] == "yes"),
        (QAFilter(review_status="unreviewed"), lambda r: True),
        (QAFilter(text="SLIPPED out"), lambda r: "slipped out" in r["explanation"]),
        (QAFilter(episode_id=qa[0]["episode_id"]), lambda r: r["episode_id"] == qa[0]["episode_id"]),
    ]
    for flt, keep in cases:
        expected = sorted(r["qa_id"] for r in qa if keep(r))
        assert [r["qa_id"] for r in _all(ingested_ro, flt)] == expected, flt
        assert ingested_ro.facets(flt)["total"] == len(expected), flt


def test_effective_values_and_review_status(curated: Store) -> None:
    qa = curated.test_qa  # type: ignore[attr-defined]
    first = curated.qa(qa[0]["qa_id"])
    assert first is not None
    assert first["review_status"] == "corrected" and first["label"] != qa[0]["label"]
    assert first["original_label"] == qa[0]["label"] and first["explanation"] == "Corrected: 100%_sure"
    assert first["failure_type"] == "slip" and first["label_revision"] == 1
    assert curated.qa(qa[12]["qa_id"])["review_status"] == "accepted"  # type: ignore[index]
    assert curated.qa("nope") is None
    rejected = [r["qa_id"] for r in _all(curated, QAFilter(review_status="rejected"))]
    assert rejected == [r["qa_id"] for r in qa[15:18]]
    reviewed = _all(curated, QAFilter(review_status=("accepted", "rejected")))
    assert len(reviewed) == 8
    effective_no = {r["qa_id"] for r in qa if r["label"] == "no"} ^ {r["qa_id"] for r in qa[:10]}
    assert {r["qa_id"] for r in _all(curated, QAFilter(label="no"))} == effective_no
    corrected_slip = _all(curated, QAFilter(failure_type="slip", review_status="corrected"))
    assert len(corrected_slip) == 10


def test_text_search_escapes_like_wildcards(curated: Store) -> None:
    assert len(_all(curated, QAFilter(text="100%_sure"))) == 10
    assert _all(curated, QAFilter(text="100%_surf")) == []
    assert _all(curated, QAFilter(text="corrected: 1000")) == []
    assert len(_all(curated, QAFilter(text="%"))) == 10  # a literal percent sign, not "anything"


def test_split_filters_use_the_latest_version(curated: Store) -> None:
    episodes = curated.test_episodes  # type: ignore[attr-defined]
    qa = curated.test_qa  # type: ignore[attr-defined]
    test_eps = {ep for i, ep in enumerate(episodes) if (i + 2) % 3 == 2}
    rows = _all(curated, QAFilter(split="main", split_part="test"))
    assert {r["episode_id"] for r in rows} == test_eps
    assert all(r["split_part"] == "test" and r["split_version"] == 2 for r in rows)
    old = _all(curated, QAFilter(split="main", split_version=1, split_part="test"))
    assert {r["episode_id"] for r in old} == {ep for i, ep in enumerate(episodes) if (i + 1) % 3 == 2}
    assert len(_all(curated, QAFilter(split="main"))) == len(qa)
    assert _all(curated, QAFilter(split="no-such-split")) == []
    facets = curated.facets(QAFilter(split="main"))
    assert sum(facets["split"]["main"].values()) == len(qa)
    assert curated.facets(QAFilter(split="main", task=rows[0]["task"]))["split"]["main"]["test"] == len(
        [r for r in rows if r["task"] == rows[0]["task"]]
    )
    assert curated.facets()["split"] == {}  # part counts need a split in the filter
    stats = curated.stats()
    assert stats["by_split"]["main"]["test"] == len(rows)
    assert sum(stats["episodes_by_split"]["main"].values()) == len(episodes)


def test_prediction_correctness_filters_and_facets(curated: Store) -> None:
    qa = curated.test_qa  # type: ignore[attr-defined]
    wrong = _all(curated, QAFilter(prediction_run="run1", correct=False))
    assert [r["qa_id"] for r in wrong] == [r["qa_id"] for i, r in enumerate(qa[:100]) if i % 3 == 0]
    assert all(r["prediction_correct"] is False and r["prediction_text"] == "Yes." for r in wrong)
    assert len(_all(curated, QAFilter(prediction_run="run1"))) == 100
    assert curated.facets(QAFilter(prediction_run="run1"))["correct"] == {"correct": 66, "incorrect": 34}
    assert curated.facets()["correct"] == {}
    assert [p["run_name"] for p in curated.predictions(qa[0]["qa_id"])] == ["first"]
    with pytest.raises(ValueError, match="prediction_run"):
        QAFilter(correct=True)


def test_finding_rule_uses_the_latest_check_run(curated: Store) -> None:
    qa = curated.test_qa  # type: ignore[attr-defined]
    rows = _all(curated, QAFilter(finding_rule="yes_after_failure"))
    assert [r["qa_id"] for r in rows] == [r["qa_id"] for r in qa[5:8]]


def test_facets_match_counts(curated: Store) -> None:
    qa = curated.test_qa  # type: ignore[attr-defined]
    facets = curated.facets(QAFilter(failure_mode="rotation"))
    # The mode is the effective one: pairs corrected to "slip" (qa 0..9) left the rotation mode.
    corrected_ids = {r["qa_id"] for r in qa[:10]}
    rows = [r for r in qa if r["failure_mode"] == "rotation" and r["qa_id"] not in corrected_ids]
    assert facets["failure_type"] == dict(Counter(r["failure_type"] for r in rows))
    assert facets["task"] == dict(Counter(r["task"] for r in rows))
    assert facets["failure_mode"] == {"rotation": len(rows)}
    assert sum(facets["review_status"].values()) == facets["total"] == len(rows)
    assert sum(facets["label"].values()) == len(rows)
    assert set(facets["keyframe"]) <= {0, 1, 2, 3}
    slip = curated.facets(QAFilter(failure_mode="slip"))
    assert slip["total"] == len([r for r in qa if r["failure_mode"] == "slip" or r["qa_id"] in corrected_ids])


def test_next_unreviewed_skips_reviewed_and_wraps(curated: Store) -> None:
    qa = curated.test_qa  # type: ignore[attr-defined]
    first = curated.next_unreviewed()
    assert first is not None and first["qa_id"] == qa[18]["qa_id"]
    after_last = curated.next_unreviewed(after=qa[-1]["qa_id"])
    assert after_last is not None and after_last["qa_id"] == qa[18]["qa_id"]  # wrapped around
    nxt = curated.next_unreviewed(after=qa[18]["qa_id"])
    assert nxt is not None and nxt["qa_id"] == qa[19]["qa_id"]
    assert curated.next_unreviewed(QAFilter(review_status="accepted")) is not None  # overridden: unreviewed only
    assert curated.next_unreviewed(QAFilter(task="no-such-task")) is None


def test_stats_shape(ingested_ro: Store) -> None:
    stats = ingested_ro.stats()
    assert stats["episodes"] == 60 and stats["qa"] == 240 and stats["shards"] == 3
    assert sum(stats["by_failure_type"].values()) == 240
    assert sum(stats["by_task"].values()) == 240
    assert sum(stats["episodes_by_failure_type"].values()) == 60
    assert stats["by_split"] == {} and stats["revision"] == 0


def test_episode_detail_reads_shard_parquet(ingested: Store) -> None:
    episode = _shard_rows(ingested, "episodes.parquet")[7]
    eid = episode["episode_id"]
    images = ingested.root / "images" / episode["task"] / eid
    images.mkdir(parents=True)
    for name in ("front_0.png", "front_1.png", "wrist_0.png"):
        (images / name).write_bytes(b"\x89PNG")
    detail = ingested.episode_detail(eid)
    assert detail is not None
    assert detail.episode["episode_id"] == eid and detail.episode["failure_type"] == episode["failure_type"]
    assert [k["k"] for k in detail.keyframes] == [0, 1, 2, 3]
    assert [q["subtask"] for q in detail.qa] == [0, 1, 2, 3]
    assert detail.steps.num_rows == 3 and detail.steps.column("step").to_pylist() == [0, 1, 2]
    assert set(detail.steps.column("episode_id").to_pylist()) == {eid}
    assert detail.objects.num_rows == 3
    assert sorted(detail.images) == ["front_0", "front_1", "wrist_0"]
    assert all(q["grid_file"] == ingested.root.resolve() / q["grid_path"] for q in detail.qa)
    assert detail.shard_path == ingested.root.resolve() / "shards" / episode["shard_id"]
    assert detail.problems == []
    assert ingested.episode_detail("missing") is None


def test_sql_is_read_only(ingested: Store) -> None:
    from store import ReadOnlyQueryError

    assert ingested.sql("SELECT count(*) AS n FROM qa").dicts() == [{"n": 240}]
    assert ingested.sql("WITH t AS (SELECT 1 AS x) SELECT * FROM t").rows == [(1,)]
    assert ingested.sql("DESCRIBE qa").rows
    for bad in ("DELETE FROM qa", "DROP TABLE qa", "SELECT 1; DELETE FROM qa", "CHECKPOINT", "SET threads = 1",
                "ATTACH 'x.duckdb'", "COPY qa TO 'x.csv'"):
        with pytest.raises(ReadOnlyQueryError):
            ingested.sql(bad)
    with pytest.raises(Exception, match="read-only"):
        ingested.sql("EXPLAIN ANALYZE DELETE FROM qa")
    assert ingested.stats()["qa"] == 240


def test_store_path_defaults(tmp_path: Path) -> None:
    from store import default_store_path

    assert default_store_path(tmp_path) == tmp_path / "store.duckdb"


def _effective_rows(st: Store) -> list[dict[str, Any]]:
    """Every QA pair with its effective values, computed in Python from the shards and current_label.

    The rule (store.effective): a current_label row's values win whatever its status; the mode
    follows the effective failure type.
    """
    from failgen_core.dataset.vocabulary import FAILURE_MODES

    episodes = {r["episode_id"]: r for r in _shard_rows(st, "episodes.parquet")}
    with st.cursor() as cur:
        labels = {r[0]: r[1:] for r in cur.execute(
            "SELECT qa_id, label, failure_type, explanation, status FROM current_label").fetchall()}
        parts = dict(cur.execute("SELECT episode_id, part FROM split_assignment WHERE version = 2").fetchall())
        correct = dict(cur.execute("SELECT qa_id, correct FROM prediction WHERE run_id = 'run1'").fetchall())
    out = []
    for r in _shard_rows(st, "qa.parquet"):
        label, ftype, expl, status = labels.get(r["qa_id"], (None, None, None, "unreviewed"))
        ftype = ftype or r["failure_type"]
        out.append({
            **r,
            "label": label or r["label"],
            "failure_type": ftype,
            "failure_mode": {"none": "none", **FAILURE_MODES}.get(ftype, r["failure_mode"]),
            "explanation": expl or r["explanation"],
            "review_status": status,
            "keyframe": episodes[r["episode_id"]]["failure_keyframe"],
            "split_part": parts.get(r["episode_id"]),
            "correct": correct.get(r["qa_id"], "missing"),
        })
    return out


@pytest.mark.parametrize(
    "flt, keep",
    [
        (QAFilter(), lambda r: True),
        (QAFilter(label="no"), lambda r: r["label"] == "no"),
        (QAFilter(failure_type="slip"), lambda r: r["failure_type"] == "slip"),
        (QAFilter(review_status="corrected"), lambda r: r["review_status"] == "corrected"),
        (QAFilter(review_status=("unreviewed", "accepted")), lambda r: r["review_status"] in ("unreviewed", "accepted")),
        (QAFilter(text="corrected"), lambda r: "corrected" in r["explanation"].lower()),
        (QAFilter(text="0%_S"), lambda r: "0%_s" in r["explanation"].lower()),  # % and _ match literally
        (QAFilter(failure_mode="rotation", label="yes"), lambda r: r["failure_mode"] == "rotation" and r["label"] == "yes"),
        (QAFilter(split="main", split_part=("val", "test")), lambda r: r["split_part"] in ("val", "test")),
        (QAFilter(split="main"), lambda r: r["split_part"] is not None),  # a join and no condition
        (QAFilter(prediction_run="run1", label="no"), lambda r: r["correct"] != "missing" and r["label"] == "no"),
    ],
)
def test_facets_equal_brute_force(curated: Store, flt: QAFilter, keep: Any) -> None:
    rows = [r for r in _effective_rows(curated) if keep(r)]
    facets = curated.facets(flt)
    assert facets["total"] == len(rows)
    for dim in ("task", "failure_type", "failure_mode", "keyframe", "label", "review_status"):
        assert facets[dim] == dict(Counter(r[dim] for r in rows)), dim
    if flt.split is not None:
        assert facets["split"] == {"main": dict(Counter(r["split_part"] for r in rows))}
    if flt.prediction_run is not None:
        names = {True: "correct", False: "incorrect"}
        assert facets["correct"] == dict(Counter(names[r["correct"]] for r in rows))
    page_ids = [r["qa_id"] for r in _all(curated, flt, limit=17)]
    assert page_ids == sorted(r["qa_id"] for r in rows)


def test_windowed_pages_equal_brute_force(curated: Store, monkeypatch: pytest.MonkeyPatch) -> None:
    from store import queries

    monkeypatch.setattr(queries, "FIRST_WINDOW_ROWS", 3)  # 240 rows: pages now span many windows
    rows = _effective_rows(curated)
    for flt, keep in [
        (QAFilter(), lambda r: True),
        (QAFilter(failure_type="slip", review_status="corrected"), lambda r: r["failure_type"] == "slip"
         and r["review_status"] == "corrected"),
        (QAFilter(task="no-such-task"), lambda r: False),
        (QAFilter(split="main", split_part="train", label="no"), lambda r: r["split_part"] == "train"
         and r["label"] == "no"),
    ]:
        expected = sorted(r["qa_id"] for r in rows if keep(r))
        for limit in (1, 5, 50):
            assert [r["qa_id"] for r in _all(curated, flt, limit=limit)] == expected, (flt, limit)
    # A cursor that is not a hex id still pages correctly (one unbounded window).
    after = curated.page(QAFilter(), after_qa_id="8~not-hex", limit=500).rows
    assert [r["qa_id"] for r in after] == sorted(r["qa_id"] for r in rows if r["qa_id"] > "8~not-hex")


def test_windows_tile_the_key_range() -> None:
    from store.queries import _windows

    bounds = _windows("0123456789abcdef", 1_000_000)
    assert bounds[0][0] == "0123456789abcdef" and bounds[-1][1] is None
    for (_, upper), (lower, _) in zip(bounds, bounds[1:], strict=False):
        assert upper == lower
    assert all(lo < hi for lo, hi in bounds if lo is not None and hi is not None)
    assert _windows(None, 10) == [(None, None)]
    assert _windows("zz", 10**7) == [("zz", None)]
