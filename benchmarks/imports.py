"""Benchmark ``failatlas import llava``: items/s for small grids and for 10,000-px-wide grids, then ingest.

Prints JSON lines. Usage: ``.venv/bin/python benchmarks/imports.py [--items 2000] [--wide 20]``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from PIL import Image  # noqa: E402

from failgen_core.importers import import_llava  # noqa: E402
from store import Store  # noqa: E402


def _write_source(folder: Path, n: int, size: tuple[int, int], fmt: str, distinct: int) -> Path:
    images = folder / "images"
    images.mkdir(parents=True)
    ext = ".jpg" if fmt == "JPEG" else ".png"
    for i in range(distinct):
        img = Image.new("RGB", size, (i * 7 % 256, 90, 160))
        for x in range(0, size[0], 97):
            img.paste((255, 255, 255), (x, 0, x + 3, size[1]))
        buf = io.BytesIO()
        img.save(buf, format=fmt)
        (images / f"g{i}{ext}").write_bytes(buf.getvalue())
    items = [{"id": f"q{i}", "image": f"g{i % distinct}{ext}",
              "conversations": [{"from": "human", "value": "<image>\nDid the robot succeed at sub-task 1?"},
                                {"from": "gpt", "value": "No, the cube slipped out of the gripper." if i % 2 else "Yes."}]}
             for i in range(n)]
    path = folder / "data.json"
    path.write_text(json.dumps(items))
    return path


def _run(label: str, n: int, size: tuple[int, int], fmt: str, distinct: int, workers: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        src = _write_source(folder / "src", n, size, fmt, distinct)
        start = time.perf_counter()
        report = import_llava(src, images=src.parent / "images", out=folder / "root", workers=workers)
        seconds = time.perf_counter() - start
        with Store.open(folder / "root" / "store.duckdb", root=folder / "root") as st:
            t0 = time.perf_counter()
            ingest = st.ingest()
            ingest_s = time.perf_counter() - t0
        print(json.dumps({
            "bench": "import_llava", "case": label, "items": n, "distinct_images": distinct,
            "image_px": list(size), "format": fmt, "workers": workers, "imported": report.imported,
            "seconds": round(seconds, 3), "items_per_s": round(n / seconds, 1),
            "distinct_images_per_s": round(distinct / seconds, 1), "ingest_s": round(ingest_s, 3),
            "ingested_rows": ingest.rows, "load": os.getloadavg()[0],
        }), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--items", type=int, default=2000)
    parser.add_argument("--wide", type=int, default=20)
    args = parser.parse_args()
    _run("small_png", args.items, (768, 256), "PNG", args.items, 2)
    _run("small_jpeg", args.items, (768, 256), "JPEG", args.items, 2)
    _run("wide_png", args.wide, (10_240, 768), "PNG", args.wide, 2)
    _run("wide_jpeg", args.wide, (10_240, 768), "JPEG", args.wide, 2)
    _run("shared_images", args.items, (768, 256), "PNG", max(1, args.items // 10), 2)


if __name__ == "__main__":
    main()
