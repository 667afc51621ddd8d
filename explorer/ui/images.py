"""Images for the UI: cached PNG reads, a page's thumbnail gallery, a bar chart drawn with Pillow.

A grid much wider than the box it is shown in (an imported 12-frame strip is 20 times as wide as
tall) is not shrunk into a sliver: :func:`fold` cuts it into rows, at its separators where it has
them, so that it keeps its aspect, fills the box's width and stays readable.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from failgen_core.importers import thumbnail_path, view_path
from store.integrity import check_image

PLACEHOLDER_RGB = (235, 235, 235)
_CACHE_LOCK = threading.Lock()


def placeholder(text: str = "no image", size: tuple[int, int] = (320, 120)) -> np.ndarray:
    """A light grey image with ``text`` in it (for a missing or unreadable file)."""
    img = Image.new("RGB", size, PLACEHOLDER_RGB)
    ImageDraw.Draw(img).text((10, size[1] // 2 - 6), text, fill=(90, 90, 90), font=_font(14))
    return np.asarray(img)


@functools.lru_cache(maxsize=8)
def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has no sized default font
        return ImageFont.load_default()


@functools.lru_cache(maxsize=256)
def _read(path: str, mtime_ns: int) -> np.ndarray:
    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"))


def _cached(reader: Any, path: Path | str | None, *args: Any) -> np.ndarray | None:
    """``reader(path, mtime_ns, *args)`` through its LRU cache (keyed on the file's mtime, so an
    edited file is read again); None when the path is None, missing or unreadable."""
    if path is None:
        return None
    p = Path(path)
    try:
        mtime = p.stat().st_mtime_ns
        with _CACHE_LOCK:
            return reader(str(p), mtime, *args)
    except (OSError, ValueError):
        return None


def read_rgb(path: Path | str | None) -> np.ndarray | None:
    """The image at ``path`` as an (h, w, 3) uint8 array, or None when missing/unreadable (cached)."""
    return _cached(_read, path)


def thumbnail(rgb: np.ndarray, width: int) -> np.ndarray:
    """``rgb`` scaled to ``width`` pixels wide (aspect kept)."""
    h, w = rgb.shape[:2]
    height = max(1, round(h * width / w))
    return np.asarray(Image.fromarray(rgb).resize((width, height), Image.Resampling.BILINEAR))


def fold_rows(shape: tuple[int, ...], box: tuple[int, int]) -> int:
    """How many rows :func:`fold` cuts an image of ``shape`` (h, w, ...) into for a ``box`` (width, height):
    the count that brings its aspect closest to the box's (1 for any image not much wider than the box)."""
    h, w = int(shape[0]), int(shape[1])
    if h <= 0 or w <= 0:
        return 1
    rows = int(round(float(np.sqrt((w / h) / (box[0] / box[1])))))
    return int(min(max(rows, 1), max(1, w // max(h, 1))))  # never cut narrower than tall


def _cuts(rgb: np.ndarray, rows: int) -> list[int]:
    """Column indices cutting ``rgb`` into ``rows`` pieces: each near an even cut, moved onto the
    flattest column nearby (a separator between two frames, where the grid has one)."""
    w = rgb.shape[1]
    flat = rgb[..., :3].astype(np.float32).std(axis=0).mean(axis=1)  # 0 on a one-colour column
    window = max(1, w // (4 * rows))
    cuts = [0]
    for i in range(1, rows):
        ideal = round(i * w / rows)
        lo, hi = max(cuts[-1] + 1, ideal - window), min(w - 1, ideal + window)
        cuts.append(int(lo + np.argmin(flat[lo:hi + 1])) if hi >= lo else ideal)
    return [*cuts, w]


def fold(rgb: np.ndarray, box: tuple[int, int], *, gap: int = 4) -> np.ndarray:
    """``rgb`` at the box's width: as it is when its aspect suits the box, else cut into
    :func:`fold_rows` rows stacked top to bottom (``gap`` white pixels between them)."""
    width = int(box[0])
    rows = fold_rows(rgb.shape, box)
    if rows == 1:
        return thumbnail(rgb, width)
    cuts = _cuts(rgb, rows)
    pieces = [rgb[:, a:b, :3] for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    scale = width / max(p.shape[1] for p in pieces)
    h = max(1, round(rgb.shape[0] * scale))
    out = np.full((rows * h + (rows - 1) * gap, width, 3), 255, dtype=np.uint8)
    for i, piece in enumerate(pieces):
        pw = max(1, round(piece.shape[1] * scale))
        img = Image.fromarray(np.ascontiguousarray(piece)).resize((pw, h), Image.Resampling.LANCZOS)
        out[i * (h + gap):i * (h + gap) + h, :pw] = np.asarray(img)
    return out


def fit_width(rgb: np.ndarray, width: int) -> np.ndarray:
    """``rgb`` enlarged to ``width`` pixels wide when it is narrower (never shrunk): a grid shown in
    the pair panel fills it, so its frame numbers stay legible."""
    h, w = rgb.shape[:2]
    if w >= width:
        return rgb
    return np.asarray(Image.fromarray(rgb).resize((width, max(1, round(h * width / w))), Image.Resampling.LANCZOS))


def framed(rgb: np.ndarray, *, border: int = 2, color: tuple[int, int, int] = (150, 150, 150)) -> np.ndarray:
    """``rgb`` inside a thin frame (a grid's white, not-yet-observed columns stay visible)."""
    h, w = rgb.shape[:2]
    out = np.empty((h + 2 * border, w + 2 * border, 3), dtype=np.uint8)
    out[:] = color
    out[border:border + h, border:border + w] = rgb[..., :3]
    return out


PANEL_ASPECT = 1.8  # the pair panel's grid box: width / height


def fit_box(rgb: np.ndarray, box: tuple[int, int]) -> np.ndarray:
    """``rgb`` scaled (up or down, aspect kept) to the largest size inside ``box`` (width, height)."""
    h, w = rgb.shape[:2]
    scale = min(box[0] / w, box[1] / h)
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    if size == (w, h):
        return rgb
    return np.asarray(Image.fromarray(rgb[..., :3]).resize(size, Image.Resampling.LANCZOS))


@functools.lru_cache(maxsize=64)
def _panel_grid(path: str, mtime_ns: int, width: int, height: int) -> np.ndarray:
    rgb = _read(path, mtime_ns)
    box = (width, min(height, round(width / PANEL_ASPECT)))
    if fold_rows(rgb.shape, box) > 1:
        return framed(fold(rgb, box))
    return framed(fit_box(rgb, (width, height)))


def panel_grid(path: Path | str | None, width: int, height: int | None = None) -> np.ndarray | None:
    """A grid as the pair panel shows it (cached; None if unreadable): scaled to fill ``width`` and at
    most ``height`` pixels (folded into rows when far wider than the panel), framed."""
    return _cached(_panel_grid, path, width, height or round(width / PANEL_ASPECT))


def image_shape(path: Path | str | None) -> tuple[int, int] | None:
    """(height, width) of an image file from its header, or None when unreadable."""
    if path is None:
        return None
    try:
        with Image.open(path) as img:
            return img.height, img.width
    except (OSError, ValueError):
        return None


GALLERY_ASPECT = 1.5  # a gallery cell: width / height


def gallery(items: Sequence[tuple[str, Path | None]], *, columns: int = 4, cell_width: int = 200) -> np.ndarray:
    """A contact sheet of grid thumbnails, each captioned (e.g. with its row number in the results).

    A thumbnail keeps its aspect and the cell's width; one much wider than a cell is folded into
    rows (:func:`fold`), so a 12-frame strip stays readable.

    Args:
        items: (caption, image path) per thumbnail, in display order.
        columns: thumbnails per row.
        cell_width: pixel width of one thumbnail.
    """
    if not items:
        return placeholder("no results")
    box = (cell_width, round(cell_width / GALLERY_ASPECT))
    thumbs = []
    for caption, path in items:
        rgb = read_rgb(path)
        thumbs.append((caption, fold(rgb, box) if rgb is not None else placeholder("missing", (cell_width, cell_width // 2))))
    cell_h = max(t.shape[0] for _, t in thumbs) + 22
    rows = (len(thumbs) + columns - 1) // columns
    sheet = Image.new("RGB", (columns * (cell_width + 6) + 6, rows * (cell_h + 6) + 6), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    font = _font(14)
    for i, (caption, t) in enumerate(thumbs):
        x = 6 + (i % columns) * (cell_width + 6)
        y = 6 + (i // columns) * (cell_h + 6)
        draw.text((x, y + 2), caption, fill=(20, 20, 20), font=font)
        sheet.paste(Image.fromarray(t), (x, y + 20))
    return np.asarray(sheet)


def bar_chart(
    groups: Sequence[str], series: dict[str, Sequence[float | None]], *, title: str = "", width: int = 640,
    bar_height: int = 14, value_range: tuple[float, float] = (0.0, 1.0),
) -> np.ndarray:
    """A horizontal grouped bar chart (one group per row, one bar per series) as an RGB array.

    Args:
        groups: row labels (e.g. failure types).
        series: name -> one value per group (None for a missing value).
        title: text above the chart.
        width: image width in pixels.
        bar_height: pixel height of one bar.
        value_range: the values mapped to the bar area's left and right edges.
    """
    palette = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189)]
    names = list(series)
    label_w, right_pad, top = 170, 60, 40 + 18 * ((len(names) + 2) // 3)
    group_h = bar_height * max(1, len(names)) + 8
    height = top + group_h * max(1, len(groups)) + 10
    img = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(img)
    font = _font(13)
    draw.text((8, 6), title, fill=(0, 0, 0), font=_font(15))
    for i, name in enumerate(names):
        x, y = 8 + (i % 3) * 200, 26 + 18 * (i // 3)
        draw.rectangle((x, y + 2, x + 12, y + 14), fill=palette[i % len(palette)])
        draw.text((x + 18, y), name, fill=(0, 0, 0), font=font)
    lo, hi = value_range
    span = (hi - lo) or 1.0
    area = width - label_w - right_pad
    for g, group in enumerate(groups):
        y0 = top + g * group_h
        draw.text((8, y0 + group_h // 2 - 8), group[:24], fill=(0, 0, 0), font=font)
        for s, name in enumerate(names):
            value = series[name][g]
            y = y0 + s * bar_height
            if value is None:
                draw.text((label_w, y), "n/a", fill=(120, 120, 120), font=font)
                continue
            frac = min(1.0, max(0.0, (float(value) - lo) / span))
            draw.rectangle((label_w, y + 1, label_w + int(area * frac), y + bar_height - 2),
                           fill=palette[s % len(palette)])
            draw.text((label_w + int(area * frac) + 4, y - 1), f"{value:.2f}", fill=(0, 0, 0), font=font)
    return np.asarray(img)


def gallery_source(store: Any, grid_path: str, *, cell_width: int) -> Path | None:
    """The file a gallery cell shows: the grid's thumbnail, or its view when the thumbnail is so
    flat that folding it into rows would show too few pixels (an imported strip's thumbnail is
    256x18: its view has the pixels)."""
    thumb = dataset_image(store, grid_path, variant="thumb")
    shape = image_shape(thumb)
    box = (cell_width, round(cell_width / GALLERY_ASPECT))
    if shape is None or fold_rows(shape, box) == 1 or shape[1] >= 2 * cell_width:
        return thumb
    return dataset_image(store, grid_path, variant="view")


def dataset_image(store: Any, grid_path: str, *, variant: str) -> Path | None:
    """The file that shows a grid: its thumbnail (``variant="thumb"``) or downscaled view (``"view"``)
    when the dataset has one (imported grids can be JPEGs 10,000 px wide), else the grid itself.

    Returns None when the path escapes the dataset root.
    """
    derived = thumbnail_path(grid_path) if variant == "thumb" else view_path(grid_path)
    try:
        path = store.resolve_path(derived)
        return path if path.is_file() else store.resolve_path(grid_path)
    except ValueError:
        return None


# What the pair panel shows instead of a grid it must not show, by problem kind.
GRID_PROBLEM_TEXT = {"missing": "grid image missing", "checksum": "grid image damaged (checksum mismatch)",
                     "unreadable": "grid image unreadable", "escape": "grid path outside the dataset"}


@functools.lru_cache(maxsize=4096)
def _grid_problem(path: str, mtime_ns: int, size: int, sha256: str | None) -> str | None:
    problem = check_image(Path(path), "quick", sha256=sha256)
    return None if problem is None else GRID_PROBLEM_TEXT.get(problem.kind, "grid image unreadable")


def grid_problem(store: Any, grid_path: str, sha256: str | None) -> str | None:
    """Why a pair's grid must not be shown (missing, escaping the root, or not the bytes its writer
    recorded: :func:`store.integrity.check_image`, no decoding), or None. Cached per file version."""
    try:
        path = store.resolve_path(grid_path)
    except ValueError:
        return GRID_PROBLEM_TEXT["escape"]
    try:
        st = path.stat()
    except OSError:
        return GRID_PROBLEM_TEXT["missing"]
    return _grid_problem(str(path), st.st_mtime_ns, st.st_size, sha256)
