"""Dataset paths resolve inside the root; a path that escapes it is refused."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from store import PathEscapeError, Store
from store.paths import resolve_inside


@pytest.mark.parametrize(
    "rel",
    ["../outside.png", "grids/../../outside.png", "/etc/passwd", "grids/a/../../../x", "", "a\x00b", "C:/x.png"],
)
def test_escaping_paths_are_refused(tmp_path: Path, rel: str) -> None:
    with pytest.raises(PathEscapeError) as info:
        resolve_inside(tmp_path, rel)
    assert repr(rel) in str(info.value)


def test_inside_paths_resolve(tmp_path: Path) -> None:
    assert resolve_inside(tmp_path, "grids/t/e/0.png") == tmp_path.resolve() / "grids/t/e/0.png"
    assert resolve_inside(tmp_path, "grids/../images/x.png") == tmp_path.resolve() / "images/x.png"


def test_symlink_out_of_the_root_is_refused(tmp_path: Path) -> None:
    root = tmp_path / "root"
    root.mkdir()
    (tmp_path / "secret").mkdir()
    os.symlink(tmp_path / "secret", root / "images")
    with pytest.raises(PathEscapeError, match="escapes the dataset root"):
        resolve_inside(root, "images/x.png")


def test_store_refuses_escaping_grid_paths_in_episode_detail(ingested: Store) -> None:
    row = ingested.page(limit=1).rows[0]
    with ingested.cursor() as cur:
        cur.execute("UPDATE qa SET grid_path = '../../etc/passwd' WHERE qa_id = ?", [row["qa_id"]])
    with pytest.raises(PathEscapeError, match="escapes the dataset root"):
        ingested.resolve_path("../../etc/passwd")
    detail = ingested.episode_detail(row["episode_id"])
    assert detail is not None
    bad = [q for q in detail.qa if q["qa_id"] == row["qa_id"]][0]
    assert bad["grid_file"] is None
    assert any("../../etc/passwd" in p for p in detail.problems)
    assert all(q["grid_file"] is not None for q in detail.qa if q["qa_id"] != row["qa_id"])
