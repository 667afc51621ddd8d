"""Where the cells of a grid image are: rows x columns of equal cells between uniform separator lines.

A grid is ``rows`` camera images (top to bottom) by ``columns`` frames (left to right), cells of
one size, separated by lines of one colour (the generator writes 2-px white gaps; an imported grid
may have 10-px black ones, or none). The layout of one axis is read from the image:

* a *separator* is a run of whole pixel rows (or columns) of one colour that touches neither
  border; the first one gives the cell size (the content before it) and the gap (its width);
* the layout fits when the axis holds a whole number of cell + gap periods and every gap between
  two cells is a uniform line of the separator colour (cells that are blank, e.g. frames after the
  last one shown, may have that colour too);
* a count known from the dataset (the cameras of ``camera_order``, the frames of the question)
  is checked, not assumed: a grid that does not show it is an error naming what was expected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evaluation.items import EvaluationError

__all__ = ["AxisLayout", "GridLayout", "GridLayoutError", "grid_layout"]

_TOLERANCE = 24  # colour range (0-255) still counted as one colour (JPEG noise)
_MAX_GAP_SEARCH = 64  # gaps tried when a known count is checked
_LINE_SAMPLES = 256  # pixels of a line looked at
_DEFAULT_GAP = 2  # failgen_core.grid's separator, tried first


class GridLayoutError(EvaluationError):
    """A grid image whose cells cannot be found, or that does not show the expected cameras / frames."""


@dataclass(frozen=True)
class AxisLayout:
    """The cells along one axis: ``count`` cells of ``cell`` px, ``gap`` px apart."""

    count: int
    cell: int
    gap: int

    def start(self, index: int) -> int:
        """First pixel of cell ``index``."""
        return index * (self.cell + self.gap)


@dataclass(frozen=True)
class GridLayout:
    """Rows (cameras) and columns (frames) of a grid image."""

    rows: AxisLayout
    columns: AxisLayout

    def cell(self, grid: np.ndarray, row: int, column: int) -> np.ndarray:
        """The pixels of one cell."""
        y, x = self.rows.start(row), self.columns.start(column)
        return grid[y : y + self.rows.cell, x : x + self.columns.cell]


class _Lines:
    """Whether each pixel row (axis 0) or column (axis 1) is of one colour, and which; computed on demand.

    A line is judged on about :data:`_LINE_SAMPLES` of its pixels, evenly spaced: a separator is
    uniform everywhere, and a content line that happens to look uniform must still fit the layout.
    """

    def __init__(self, grid: np.ndarray, axis: int) -> None:
        lines = grid if axis == 0 else grid.transpose(1, 0, 2)
        self._lines = lines[:, :: max(1, lines.shape[1] // _LINE_SAMPLES)]
        self.n = lines.shape[0]
        self._uniform = np.zeros(self.n, dtype=bool)
        self._colour = np.zeros((self.n, 3), dtype=np.int16)
        self._known = np.zeros(self.n, dtype=bool)

    def _compute(self, index: slice) -> None:
        block = self._lines[index]
        low, high = block.min(axis=1).astype(np.int16), block.max(axis=1).astype(np.int16)
        self._uniform[index] = (high - low).max(axis=1) <= _TOLERANCE
        self._colour[index] = (low + high) // 2
        self._known[index] = True

    def all(self) -> tuple[np.ndarray, np.ndarray]:
        """(uniform, colour) of every line."""
        if not self._known.all():
            self._compute(slice(0, self.n))
        return self._uniform, self._colour

    def at(self, begin: int, end: int) -> tuple[np.ndarray, np.ndarray]:
        """(uniform, colour) of lines ``begin`` to ``end - 1``."""
        begin, end = max(begin, 0), min(end, self.n)
        if not self._known[begin:end].all():
            self._compute(slice(begin, end))
        return self._uniform[begin:end], self._colour[begin:end]


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(a - b).max() <= _TOLERANCE)


def _fits(lines: _Lines, layout: AxisLayout) -> bool:
    """Every gap between two cells is uniform in one colour, and one gap at least is bounded by content."""
    if layout.count == 1 or layout.gap == 0:
        return True
    ref = None
    bounded = False
    for i in range(1, layout.count):
        end = layout.start(i)
        begin = end - layout.gap
        uniform, colour = lines.at(begin, end)
        if not uniform.all():
            return False
        ref = colour[0] if ref is None else ref
        if not all(_same(c, ref) for c in colour):
            return False
        (u_before,), (c_before,) = lines.at(begin - 1, begin)
        u_after, c_after = lines.at(end, end + 1)
        before = not (u_before and _same(c_before, ref))
        after = not (len(u_after) and u_after[0] and _same(c_after[0], ref))
        bounded = bounded or (before and after)
    return bounded


def _from_separators(lines: _Lines) -> list[AxisLayout]:
    """Layouts suggested by the separator runs of the axis, in the order of the runs."""
    uniform, colour = lines.all()
    n = lines.n
    out: list[AxisLayout] = []
    i = 1
    while i < n:
        if uniform[i] and not (uniform[i - 1] and _same(colour[i - 1], colour[i])):
            j = i
            while j + 1 < n and uniform[j + 1] and _same(colour[j + 1], colour[i]):
                j += 1
            gap, cell = j - i + 1, i
            if j + 1 < n and (n + gap) % (cell + gap) == 0:
                out.append(AxisLayout((n + gap) // (cell + gap), cell, gap))
            i = j + 1
        else:
            i += 1
    return out


def _axis(grid: np.ndarray, axis: int, expected: int | None) -> AxisLayout | None:
    """The layout of one axis (None when no layout shows ``expected`` cells)."""
    lines = _Lines(grid, axis)
    n = lines.n
    if expected == 1:
        return AxisLayout(1, n, 0)
    if expected is None:
        suggested = [a for a in _from_separators(lines) if _fits(lines, a)]
        return suggested[0] if suggested else AxisLayout(1, n, 0)
    # A known count: try its gaps, the generator's first (few lines are looked at per try).
    gaps = sorted(range(1, min(_MAX_GAP_SEARCH, n // expected) + 1), key=lambda g: (g != _DEFAULT_GAP, g))
    for gap in gaps:
        rest = n - (expected - 1) * gap
        if rest > 0 and rest % expected == 0:
            layout = AxisLayout(expected, rest // expected, gap)
            if _fits(lines, layout):
                return layout
    shown = [a for a in _from_separators(lines) if _fits(lines, a)]
    for layout in shown:  # wider separators than the search covers
        if layout.count == expected:
            return layout
    if shown:  # the image shows another count
        return None
    return AxisLayout(expected, n // expected, 0) if n % expected == 0 else None  # cells without separators


def grid_layout(grid: np.ndarray, *, rows: int | None = None, columns: int | None = None,
                where: str = "grid") -> GridLayout:
    """The layout of a grid image (H, W, 3 uint8).

    Args:
        grid: the image.
        rows: the number of camera rows the dataset says it has; None to read it from the image.
        columns: the number of frames; None to read it from the image.
        where: what the image is, for messages (e.g. "QA 5: grids/x/0.png").

    Raises:
        GridLayoutError: the image does not show ``rows`` x ``columns`` cells of one size.
    """
    height, width = grid.shape[:2]
    found = {}
    for name, axis, expected, across in (("rows", 0, rows, "camera"), ("columns", 1, columns, "frame")):
        layout = _axis(grid, axis, expected)
        if layout is None:
            raise GridLayoutError(
                f"{where} ({width}x{height} px) does not show {expected} {across} {name} of one size: expected "
                f"cells of equal size separated by uniform lines of one colour (any width, or none)")
        found[name] = layout
    return GridLayout(rows=found["rows"], columns=found["columns"])
