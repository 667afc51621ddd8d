"""Collaborators are typed against store.protocols.StoreLike: no ``store: Any``, no ingest <-> store cycle."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TYPED = sorted((ROOT / "annotations").glob("*.py")) + [ROOT / "store" / "ingest.py", ROOT / "store" / "items.py"]


@pytest.mark.parametrize("path", TYPED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_no_untyped_store_parameter(path: Path) -> None:
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            for arg in [*node.args.args, *node.args.kwonlyargs]:
                if arg.arg == "store":
                    assert arg.annotation is not None and ast.unparse(arg.annotation) == "StoreLike", (
                        f"{path.name}:{node.lineno} {node.name}(store: {ast.unparse(arg.annotation) if arg.annotation else ''})")


def test_ingest_does_not_import_the_store_facade() -> None:
    tree = ast.parse((ROOT / "store" / "ingest.py").read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "store.store" not in imported and "store" not in imported


def test_the_store_satisfies_the_protocol(tmp_path: Path) -> None:
    from store import Store, StoreLike

    with Store.open(tmp_path / "s.duckdb") as st:
        assert isinstance(st, StoreLike)
