"""The image grid of a QA pair: rows = cameras, columns = frames, the future left white.

For an episode with K sub-tasks there are K + 1 frames (frame 0 = initial scene, frame k + 1 =
state after sub-task k) and K grids. The grid of sub-task k shows frames 0..k+1 as real images and
paints the remaining columns white. Each real cell carries its frame number in
a small dark box in its top-left corner, drawn with a built-in bitmap font so that rendering needs
no font files and looks the same on every machine.

Typical use by the generation runner::

    paths = save_episode_grids(frames, camera_order=("front", "overhead", "wrist"),
                               num_frames=K + 1, out_dir=root / "grids" / task / episode_id)

The question text must describe the same ``camera_order`` (see :mod:`failgen_core.qa`).
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator, Mapping, Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = [
    "COMPOSED_GRIDS",
    "GRID_LAYOUT_FILE",
    "LABEL_BOX_COLOR",
    "WHITE",
    "ComposedGrids",
    "compose_grid_png",
    "composed_grid_file",
    "decode_png",
    "encode_png",
    "episode_grid_pngs",
    "frame_label_box",
    "grid_shape",
    "render_episode_grids",
    "render_grid",
    "save_episode_grids",
    "save_grid_png",
]

WHITE = 255
LABEL_BOX_COLOR = (24, 24, 24)  # near-black box behind the white digits

# 3x5 bitmap digits, one string per row; "1" = lit pixel.
_DIGITS_3X5: dict[str, tuple[str, ...]] = {
    "0": ("111", "101", "101", "101", "111"),
    "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"),
    "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"),
    "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"),
    "7": ("111", "001", "001", "001", "001"),
    "8": ("111", "101", "111", "101", "111"),
    "9": ("111", "101", "111", "001", "111"),
}


def _label_scale(cell_height: int) -> int:
    # About 1/12 of the cell height per glyph: 15 px digits at 256 px, 10 px at 128 px,
    # big enough for a VLM's downscaled view and small enough to hide little of the scene.
    return max(1, round(cell_height / 80))


@lru_cache(maxsize=256)
def _label_mask(scale: int, number: int) -> np.ndarray:
    """Boolean mask (h, w) of the label box: True where a digit pixel is lit."""
    glyphs = [np.array([[c == "1" for c in row] for row in _DIGITS_3X5[d]], dtype=bool) for d in str(number)]
    pad = scale
    gap = scale
    glyph_h, glyph_w = 5 * scale, 3 * scale
    width = 2 * pad + len(glyphs) * glyph_w + (len(glyphs) - 1) * gap
    mask = np.zeros((glyph_h + 2 * pad, width), dtype=bool)
    x = pad
    for glyph in glyphs:
        mask[pad : pad + glyph_h, x : x + glyph_w] = np.kron(glyph, np.ones((scale, scale), dtype=bool))
        x += glyph_w + gap
    mask.setflags(write=False)
    return mask


def frame_label_box(cell_height: int, frame_index: int) -> tuple[int, int]:
    """Size of the frame-number box drawn in the top-left corner of a real cell.

    Args:
        cell_height: Height in pixels of one camera image.
        frame_index: The frame number drawn in the box.

    Returns:
        ``(height, width)`` in pixels of the box (before clipping to the cell).
    """
    if frame_index < 0:
        raise ValueError(f"frame_index must be >= 0, got {frame_index}")
    mask = _label_mask(_label_scale(cell_height), frame_index)
    return mask.shape[0], mask.shape[1]


def grid_shape(
    *, rows: int, columns: int, cell_height: int, cell_width: int, cell_gap_px: int = 2
) -> tuple[int, int, int]:
    """Shape ``(H, W, 3)`` of a grid of ``rows`` x ``columns`` cells separated by white gaps.

    Args:
        rows: Number of cameras.
        columns: Number of frames (K + 1).
        cell_height: Height of one camera image in pixels.
        cell_width: Width of one camera image in pixels.
        cell_gap_px: Width of the white separator between neighbouring cells.

    Returns:
        The array shape of the grid.
    """
    return (
        rows * cell_height + (rows - 1) * cell_gap_px,
        columns * cell_width + (columns - 1) * cell_gap_px,
        3,
    )


def _validate(
    frames: Mapping[str, Sequence[np.ndarray]],
    camera_order: Sequence[str],
    num_frames: int,
    frames_needed: int,
    cell_gap_px: int,
) -> tuple[int, int]:
    """Check the inputs and return the common image size ``(h, w)``."""
    if isinstance(camera_order, str):
        # A bare string would silently iterate over its characters.
        raise ValueError(f"camera_order must be a sequence of camera names, got the string {camera_order!r}")
    if not camera_order:
        raise ValueError("camera_order is empty: a grid needs at least one camera row")
    if len(set(camera_order)) != len(camera_order):
        raise ValueError(f"camera_order has duplicate cameras: {list(camera_order)}")
    if num_frames < 2:
        raise ValueError(f"num_frames must be >= 2 (K + 1 with K >= 1 sub-tasks), got {num_frames}")
    if cell_gap_px < 0:
        raise ValueError(f"cell_gap_px must be >= 0, got {cell_gap_px}")
    size: tuple[int, int] | None = None
    first: str = ""
    for camera in camera_order:
        if camera not in frames:
            raise ValueError(
                f"camera {camera!r} is in camera_order but missing from frames (have {sorted(frames)})"
            )
        images = frames[camera]
        if len(images) > num_frames:
            raise ValueError(f"camera {camera!r} has {len(images)} frames, more than num_frames={num_frames}")
        if len(images) < frames_needed:
            raise ValueError(
                f"camera {camera!r}, frame {len(images)}: missing (the grid needs frames 0..{frames_needed - 1}, "
                f"got {len(images)})"
            )
        for f in range(frames_needed):
            image = images[f]
            if not isinstance(image, np.ndarray):
                raise ValueError(
                    f"camera {camera!r}, frame {f}: expected a numpy array, got {type(image).__name__}"
                )
            if image.dtype != np.uint8:
                raise ValueError(f"camera {camera!r}, frame {f}: expected dtype uint8, got {image.dtype}")
            if image.ndim != 3 or image.shape[2] != 3:
                raise ValueError(
                    f"camera {camera!r}, frame {f}: expected an HxWx3 RGB image, got shape {image.shape} "
                    "(drop an alpha channel with rgba[..., :3])"
                )
            if size is None:
                size, first = (image.shape[0], image.shape[1]), f"camera {camera!r}, frame {f}"
            elif (image.shape[0], image.shape[1]) != size:
                raise ValueError(
                    f"camera {camera!r}, frame {f}: image size {image.shape[0]}x{image.shape[1]} differs from "
                    f"{size[0]}x{size[1]} of {first}"
                )
    assert size is not None
    return size


def _fill_cells(
    canvas: np.ndarray,
    frames: Mapping[str, Sequence[np.ndarray]],
    camera_order: Sequence[str],
    columns: range,
    cell: tuple[int, int],
    gap: int,
    label_frames: bool,
) -> None:
    """Copy the real images of ``columns`` into ``canvas`` and draw their frame numbers."""
    h, w = cell
    scale = _label_scale(h)
    for row, camera in enumerate(camera_order):
        y = row * (h + gap)
        for f in columns:
            x = f * (w + gap)
            target = canvas[y : y + h, x : x + w]
            target[...] = frames[camera][f]
            if label_frames:
                mask = _label_mask(scale, f)[:h, :w]
                box = target[: mask.shape[0], : mask.shape[1]]
                box[...] = LABEL_BOX_COLOR
                box[mask] = WHITE


def _white_out(canvas: np.ndarray, first_column: int, cell_width: int, gap: int) -> None:
    """Paint columns ``first_column..`` white (gaps included: they are white anyway)."""
    x = first_column * (cell_width + gap) - gap if first_column > 0 else 0
    canvas[:, x:] = WHITE


def render_grid(
    frames: Mapping[str, Sequence[np.ndarray]],
    *,
    camera_order: Sequence[str],
    subtask: int,
    num_frames: int,
    label_frames: bool = True,
    cell_gap_px: int = 2,
) -> np.ndarray:
    """Render the grid image of one sub-task.

    Args:
        frames: ``frames[camera][f]`` is the RGB image (HxWx3 uint8) of frame ``f``. Cameras not in
            ``camera_order`` are ignored; frames after ``subtask + 1`` may be absent.
        camera_order: Cameras of the rows, top to bottom.
        subtask: Sub-task index k (0-based); columns 0..k+1 are real, the rest white.
        num_frames: Number of columns, K + 1 for K sub-tasks.
        label_frames: Draw the frame number in the top-left corner of each real cell.
        cell_gap_px: Width of the white separators between cells.

    Returns:
        The grid, an ``(H, W, 3)`` uint8 array (see :func:`grid_shape`).

    Raises:
        ValueError: A camera is missing, an image has another size, dtype or channel count, or
            ``subtask`` is out of range. The message names the camera and frame.
    """
    if not 0 <= subtask <= num_frames - 2:
        raise ValueError(f"subtask must be in 0..{num_frames - 2} for num_frames={num_frames}, got {subtask}")
    cell = _validate(frames, camera_order, num_frames, subtask + 2, cell_gap_px)
    shape = grid_shape(
        rows=len(camera_order),
        columns=num_frames,
        cell_height=cell[0],
        cell_width=cell[1],
        cell_gap_px=cell_gap_px,
    )
    canvas = np.full(shape, WHITE, dtype=np.uint8)
    _fill_cells(canvas, frames, camera_order, range(subtask + 2), cell, cell_gap_px, label_frames)
    return canvas


def _episode_grids_in_place(
    frames: Mapping[str, Sequence[np.ndarray]],
    camera_order: Sequence[str],
    num_frames: int,
    label_frames: bool,
    cell_gap_px: int,
) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(k, canvas)`` for k = K-1 down to 0, re-using one canvas.

    The full grid is built once; each step paints one more column white. The same array is
    yielded every time, so a consumer must use (or copy) it before advancing the generator.
    """
    cell = _validate(frames, camera_order, num_frames, num_frames, cell_gap_px)
    shape = grid_shape(
        rows=len(camera_order),
        columns=num_frames,
        cell_height=cell[0],
        cell_width=cell[1],
        cell_gap_px=cell_gap_px,
    )
    canvas = np.empty(shape, dtype=np.uint8)
    canvas[...] = WHITE
    _fill_cells(canvas, frames, camera_order, range(num_frames), cell, cell_gap_px, label_frames)
    for k in range(num_frames - 2, -1, -1):
        _white_out(canvas, k + 2, cell[1], cell_gap_px)
        yield k, canvas


def render_episode_grids(
    frames: Mapping[str, Sequence[np.ndarray]],
    *,
    camera_order: Sequence[str],
    num_frames: int,
    label_frames: bool = True,
    cell_gap_px: int = 2,
) -> list[np.ndarray]:
    """Render the grids of all K sub-tasks of an episode.

    Args:
        frames: ``frames[camera][f]`` for f = 0..K, as in :func:`render_grid` (all frames required).
        camera_order: Cameras of the rows, top to bottom.
        num_frames: K + 1.
        label_frames: Draw frame numbers.
        cell_gap_px: Width of the white separators.

    Returns:
        ``grids[k]`` is the grid of sub-task k, equal to ``render_grid(..., subtask=k)``.

    Raises:
        ValueError: As :func:`render_grid`.
    """
    grids: list[np.ndarray] = [np.empty(0, dtype=np.uint8)] * (num_frames - 1)
    for k, canvas in _episode_grids_in_place(frames, camera_order, num_frames, label_frames, cell_gap_px):
        grids[k] = canvas.copy()
    return grids


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_FILTER_UP = 2


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(image: np.ndarray, *, compress_level: int = 1) -> bytes:
    """Encode an RGB image as PNG bytes.

    PIL's encoder picks a filter per row adaptively, which costs about as much as the
    compression itself on a 2-core machine (26 ms for a 3x8 grid of 256 px cells). Rendered
    scenes are smooth vertically, so one fixed "Up" filter computed with numpy gives files of
    the same size in less than half the time. Any PNG reader decodes the result.

    Args:
        image: ``(H, W, 3)`` uint8 array.
        compress_level: zlib level 0-9.

    Returns:
        The PNG file content (8-bit RGB, no interlacing).

    Raises:
        ValueError: ``image`` is not an HxWx3 uint8 array.
    """
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        desc = f"{image.dtype} {image.shape}" if isinstance(image, np.ndarray) else type(image).__name__
        raise ValueError(f"expected an HxWx3 uint8 array, got {desc}")
    height, width = image.shape[:2]
    rows = image.reshape(height, width * 3)
    scanlines = np.empty((height, width * 3 + 1), dtype=np.uint8)
    scanlines[:, 0] = _PNG_FILTER_UP
    # Up filter: byte minus the byte above, modulo 256 (uint8 wrap-around); row 0 has a zero row above.
    scanlines[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=scanlines[1:, 1:])
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit, truecolour RGB
    return b"".join(
        (
            _PNG_SIGNATURE,
            _png_chunk(b"IHDR", header),
            _png_chunk(b"IDAT", zlib.compress(scanlines, compress_level)),
            _png_chunk(b"IEND", b""),
        )
    )


def save_grid_png(grid: np.ndarray, path: str | Path, *, compress_level: int = 1) -> Path:
    """Write an RGB image (a grid or a single camera frame) as PNG, creating the parent folder.

    Args:
        grid: ``(H, W, 3)`` uint8 image.
        path: Destination file.
        compress_level: zlib level 0-9. Level 1 is several times faster than level 6 and costs
            little size on rendered scenes with large flat and white areas.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.

    Raises:
        ValueError: ``grid`` is not an HxWx3 uint8 array (the message names ``path``).
    """
    try:
        data = encode_png(grid, compress_level=compress_level)
    except ValueError as exc:
        raise ValueError(f"save_grid_png({path}): {exc}") from None
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    return out


def save_episode_grids(
    frames: Mapping[str, Sequence[np.ndarray]],
    *,
    camera_order: Sequence[str],
    num_frames: int,
    out_dir: str | Path,
    label_frames: bool = True,
    cell_gap_px: int = 2,
    compress_level: int = 1,
) -> list[Path]:
    """Render and write the K grids of an episode as ``<out_dir>/<k>.png``.

    The full grid is built once and future columns are whitened step by step in the same buffer,
    so the cost is one image copy per cell plus K PNG encodings.

    Args:
        frames: ``frames[camera][f]`` for f = 0..K (all frames required).
        camera_order: Cameras of the rows, top to bottom.
        num_frames: K + 1.
        out_dir: Folder of the episode's grids (``grids/<task>/<episode_id>`` in a dataset).
        label_frames: Draw frame numbers.
        cell_gap_px: Width of the white separators.
        compress_level: zlib level for the PNGs.

    Returns:
        ``paths[k]`` is the file of sub-task k.

    Raises:
        ValueError: As :func:`render_grid`.
    """
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = [folder] * (num_frames - 1)
    for k, canvas in _episode_grids_in_place(frames, camera_order, num_frames, label_frames, cell_gap_px):
        paths[k] = save_grid_png(canvas, folder / f"{k}.png", compress_level=compress_level)
    return paths


def episode_grid_pngs(
    frames: Mapping[str, Sequence[np.ndarray]],
    *,
    camera_order: Sequence[str],
    num_frames: int,
    label_frames: bool = True,
    cell_gap_px: int = 2,
    compress_level: int = 1,
    known: Sequence[bytes] = (),
) -> list[bytes]:
    """The PNG bytes of the K grids of an episode, as :func:`save_episode_grids` would write them.

    Args:
        frames: ``frames[camera][f]`` for f = 0..K.
        camera_order: Cameras of the rows, top to bottom.
        num_frames: K + 1.
        label_frames: Draw frame numbers.
        cell_gap_px: Width of the white separators.
        compress_level: zlib level for the PNGs.
        known: the PNG bytes of the first grids when they are known already (an episode whose first
            frames are another's shows the same grids while only those frames are real); not encoded again.
    """
    pngs: list[bytes] = [b""] * (num_frames - 1)
    for k, canvas in _episode_grids_in_place(frames, camera_order, num_frames, label_frames, cell_gap_px):
        pngs[k] = known[k] if k < len(known) else encode_png(canvas, compress_level=compress_level)
    return pngs


# ----------------------------------------------------------------------------- grids on demand
GRID_LAYOUT_FILE = "grids.json"  # in images/<task>/<episode>/: camera_order and num_frames of its grids


def decode_png(data: bytes) -> np.ndarray:
    """Decode an RGB PNG to an ``(H, W, 3)`` uint8 array.

    Frames written by :func:`encode_png` (8-bit RGB, one IDAT chunk set, "Up" filter on every row)
    are decoded here with zlib and a cumulative sum; anything else goes to Pillow.
    """
    if data[:8] == _PNG_SIGNATURE:
        pos, idat, header = 8, [], b""
        while pos + 8 <= len(data):
            (length,) = struct.unpack(">I", data[pos:pos + 4])
            kind = data[pos + 4:pos + 8]
            if kind == b"IHDR":
                header = data[pos + 8:pos + 8 + length]
            elif kind == b"IDAT":
                idat.append(data[pos + 8:pos + 8 + length])
            elif kind == b"IEND":
                break
            pos += 12 + length
        if len(header) == 13 and header[8:] == b"\x08\x02\x00\x00\x00" and idat:
            width, height = struct.unpack(">II", header[:8])
            raw = zlib.decompress(b"".join(idat))
            if len(raw) == height * (width * 3 + 1):
                lines = np.frombuffer(raw, dtype=np.uint8).reshape(height, width * 3 + 1)
                if np.all(lines[:, 0] == _PNG_FILTER_UP):
                    rows = np.cumsum(lines[:, 1:], axis=0, dtype=np.uint8)  # uint8 wraps: undoes "Up"
                    return rows.reshape(height, width, 3)
    import io

    from PIL import Image

    with Image.open(io.BytesIO(data)) as img:
        return np.asarray(img.convert("RGB"))


def compose_grid_png(images_dir: str | Path, subtask: int) -> bytes:
    """The PNG bytes of an episode's sub-task grid, composed from the frames in its image folder.

    The same bytes as the file :func:`save_episode_grids` writes for the episode: the same frames,
    layout (``grids.json``: camera order and frame count) and encoder.

    Raises:
        FileNotFoundError: the folder has no ``grids.json`` or a frame is missing.
        ValueError: the layout is unreadable or ``subtask`` is out of range (the message names the folder).
    """
    import json

    folder = Path(images_dir)
    try:
        layout = json.loads((folder / GRID_LAYOUT_FILE).read_text())
        cameras = [str(c) for c in layout["camera_order"]]
        num_frames = int(layout["num_frames"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{folder / GRID_LAYOUT_FILE}: not a grid layout ({exc}); regenerate the episode") from None
    if not 0 <= subtask <= num_frames - 2:
        raise ValueError(f"{folder}: sub-task {subtask} is out of range 0..{num_frames - 2}")
    frames = {c: [_DECODED.frame(folder / f"{c}_{f}.png") for f in range(subtask + 2)] for c in cameras}
    grid = render_grid(frames, camera_order=cameras, subtask=subtask, num_frames=num_frames)
    return encode_png(grid)


class _DecodedFrames:
    """The last few hundred decoded frames: an episode's K grids share its frames (decoding is half the cost).

    An entry is used only while its file has the same size and modification time, so a frame
    damaged or replaced meanwhile is decoded again (and its grid then misses its checksum).
    """

    def __init__(self, max_frames: int = 192) -> None:
        import threading
        from collections import OrderedDict

        self.max_frames = max_frames
        self._frames: OrderedDict[str, tuple[tuple[int, int], np.ndarray]] = OrderedDict()
        self._lock = threading.Lock()

    def frame(self, path: Path) -> np.ndarray:
        import os

        info = os.stat(path)
        stamp = (info.st_size, info.st_mtime_ns)
        key = str(path)
        with self._lock:
            known = self._frames.get(key)
            if known is not None and known[0] == stamp:
                self._frames.move_to_end(key)
                return known[1]
        image = decode_png(path.read_bytes())
        image.flags.writeable = False
        with self._lock:
            self._frames[key] = (stamp, image)
            self._frames.move_to_end(key)
            while len(self._frames) > self.max_frames:
                self._frames.popitem(last=False)
        return image


_DECODED = _DecodedFrames()


class ComposedGrids:
    """A small cache of composed grid files, for readers that want a path (exports, explorer, evaluation).

    A dataset written without grid files (``GenerationOptions.store_grids`` off) records each grid's
    path ``grids/<task>/<episode>/<k>.png``; :meth:`file` composes a missing one from
    ``images/<task>/<episode>/`` into a private temporary folder and returns it. The newest
    ``max_files`` stay; older ones are deleted (a hard link made from one, e.g. by an export, keeps its
    bytes). A reader that holds a path longer (a training run lists every item's path first) opens
    it through :func:`ensure_grid_file`, which composes an evicted grid again under the same name.
    A dataset with its grids on disk never reaches here.
    """

    def __init__(self, max_files: int = 256) -> None:
        import threading
        from collections import OrderedDict

        self.max_files = max_files
        self._files: OrderedDict[tuple[str, str], Path] = OrderedDict()
        self._issued: dict[str, tuple[str, str]] = {}  # every file handed out -> (root, rel), evicted or not
        self._lock = threading.Lock()
        self._folder: Path | None = None

    def _cache_folder(self) -> Path:
        if self._folder is None:
            import atexit
            import shutil
            import tempfile

            self._folder = Path(tempfile.mkdtemp(prefix="failatlas-grids-"))
            atexit.register(shutil.rmtree, self._folder, True)
        return self._folder

    def file(self, root: str | Path, rel: str) -> Path | None:
        """The composed grid of dataset path ``rel`` (``grids/<task>/<episode>/<k>.png``), or None.

        None when ``rel`` is no such path or the episode's image folder holds no grid layout; a
        missing or undecodable frame also gives None (the grid then reads as missing). A frame
        damaged in a way that still decodes gives a grid whose bytes differ from the recorded
        ``grid_sha256``, which the integrity check reports.
        """
        parts = rel.split("/")
        if len(parts) != 4 or parts[0] != "grids" or not parts[3].endswith(".png") or not parts[3][:-4].isdigit():
            return None
        if any(p in ("", ".", "..") or "\\" in p for p in parts):
            return None
        key = (str(root), rel)
        with self._lock:
            known = self._files.get(key)
            if known is not None and known.is_file():
                self._files.move_to_end(key)
                return known
        images_dir = Path(root) / "images" / parts[1] / parts[2]
        if not (images_dir / GRID_LAYOUT_FILE).is_file():
            return None
        try:
            data = compose_grid_png(images_dir, int(parts[3][:-4]))
        except Exception:  # noqa: BLE001 - a missing or damaged frame (zlib, Pillow): the grid is not there
            return None
        import hashlib
        import os

        name = hashlib.sha256("\0".join(key).encode()).hexdigest()[:32]
        target = self._cache_folder() / f"{name}.png"
        tmp = target.with_name(f"{name}.{os.getpid()}.{id(data)}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, target)
        with self._lock:
            self._files[key] = target
            self._issued[str(target)] = key
            self._files.move_to_end(key)
            while len(self._files) > self.max_files:
                _, old = self._files.popitem(last=False)
                old.unlink(missing_ok=True)
        return target


    def ensure(self, path: str | Path) -> Path:
        """``path``; when it is a composed grid this cache deleted since, composed again first."""
        path = Path(path)
        with self._lock:
            key = self._issued.get(str(path))
        if key is None or path.exists():
            return path
        again = self.file(*key)
        return again if again is not None else path


COMPOSED_GRIDS = ComposedGrids()


def ensure_grid_file(path: str | Path) -> Path:
    """Open grid paths through this: a composed grid evicted from the cache is composed again
    (any other path is returned as it is)."""
    return COMPOSED_GRIDS.ensure(path)


def composed_grid_file(root: str | Path, rel: str) -> Path | None:
    """:meth:`ComposedGrids.file` of the process-wide cache (see :class:`ComposedGrids`)."""
    return COMPOSED_GRIDS.file(root, rel)
