"""Images of imported datasets: verify, place under ``grids/``, and derive a thumbnail and a view.

An imported grid keeps its bytes and its format (JPEG, PNG, or anything Pillow reads); it is
hard-linked from the source when possible, else copied. Two derived images are written beside it,
so the UI never has to ship a 10,000-pixel-wide grid to the browser to show a gallery:

* a thumbnail ``<folder>/thumbs/<stem>.png`` whose longer side is at most :data:`THUMB_MAX_SIDE`;
* a view ``<folder>/views/<stem>.<ext>`` whose longer side is at most :data:`VIEW_MAX_SIDE`, written
  only when the grid is larger than that (otherwise the grid itself is the view).

:func:`thumbnail_path` and :func:`view_path` give those paths from a grid path; ``dataset.json``
records the convention under ``"thumbnails"`` and ``"views"``.
"""

from __future__ import annotations

import io
import os
import shutil
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from failgen_core.errors import FailAtlasError

THUMB_MAX_SIDE = 256  # pixels: gallery thumbnails
VIEW_MAX_SIDE = 4096  # pixels: the largest image the UI is asked to show in full
MAX_PIXELS = 1_000_000_000  # the largest image decoded (Pillow's own guard stops at ~179 M pixels)

# Pillow's name of a format -> the file extension used for it.
FORMAT_EXTENSIONS = {"JPEG": ".jpg", "PNG": ".png", "WEBP": ".webp", "BMP": ".bmp", "GIF": ".gif",
                     "TIFF": ".tif", "PPM": ".ppm"}
_PIXEL_LIMIT_LOCK = threading.Lock()


class ImageProblem(FailAtlasError, ValueError):
    """An image that cannot be imported; the message says why.

    Attributes:
        kind: ``missing_image`` (no such file) or ``unreadable_image`` (unreadable, not an image, corrupt).
    """

    def __init__(self, message: str, *, kind: str = "unreadable_image") -> None:
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class PlacedImage:
    """A grid placed in the dataset folder, with its derived images (paths relative to the root)."""

    grid_path: str  # the grid, same bytes as the source
    thumb_path: str  # the thumbnail (PNG, longer side <= THUMB_MAX_SIDE)
    view_path: str  # the legible view: the grid itself, or a downscaled copy when larger than VIEW_MAX_SIDE
    width: int  # pixels of the grid
    height: int
    format: str  # Pillow's format name ("JPEG", "PNG", ...)
    size_bytes: int  # bytes of the grid file


def thumbnail_path(grid_path: str) -> str:
    """The thumbnail of a grid: ``a/b/<stem>.<ext>`` -> ``a/b/thumbs/<stem>.png``."""
    p = PurePosixPath(grid_path)
    return str(p.parent / "thumbs" / f"{p.stem}.png")


def view_path(grid_path: str) -> str:
    """The downscaled view of a large grid: ``a/b/<stem>.<ext>`` -> ``a/b/views/<stem>.<ext>``."""
    p = PurePosixPath(grid_path)
    return str(p.parent / "views" / p.name)


def gallery_image(root: Path, grid_path: str) -> Path:
    """The file to show in a gallery for a grid: its thumbnail when one was written, else the grid.

    Works for every dataset: generated grids have no thumbnail and are small already.
    """
    thumb = Path(root) / thumbnail_path(grid_path)
    return thumb if thumb.is_file() else Path(root) / grid_path


def legible_image(root: Path, grid_path: str) -> Path:
    """The file to show a grid in full: its downscaled view when the grid is very large, else the grid."""
    view = Path(root) / view_path(grid_path)
    return view if view.is_file() else Path(root) / grid_path


@contextmanager
def pixel_limit(max_pixels: int = MAX_PIXELS) -> Iterator[None]:
    """Raise Pillow's decompression-bomb limit to ``max_pixels`` for the duration (wide grids are legitimate)."""
    from PIL import Image

    with _PIXEL_LIMIT_LOCK:
        old = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = max(max_pixels, old or 0)
    try:
        yield
    finally:
        with _PIXEL_LIMIT_LOCK:
            Image.MAX_IMAGE_PIXELS = old


def extension_for(format_name: str, fallback: str) -> str:
    """The file extension of a Pillow format, or ``fallback`` (the source's own) when unknown."""
    return FORMAT_EXTENSIONS.get(format_name, fallback.lower() or ".img")


def probe(data: bytes | Path) -> str:
    """Pillow's format name of an image (file or bytes); raises :class:`ImageProblem` when it is none."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(data) if isinstance(data, bytes) else data) as img:
            return str(img.format)
    except FileNotFoundError:
        raise ImageProblem("image not found", kind="missing_image") from None
    except UnidentifiedImageError:
        raise ImageProblem("not an image file Pillow can read") from None
    except OSError as exc:
        raise ImageProblem(f"image cannot be read: {exc.strerror or exc}") from None


def _save_scaled(img: object, max_side: int, target: Path, fmt: str) -> None:
    from PIL import Image

    assert isinstance(img, Image.Image)
    scaled = img.copy()
    scaled.thumbnail((max_side, max_side), Image.Resampling.BICUBIC, reducing_gap=3.0)
    if fmt == "JPEG" and scaled.mode not in ("RGB", "L"):
        scaled = scaled.convert("RGB")
    target.parent.mkdir(parents=True, exist_ok=True)
    scaled.save(target, format=fmt, **({"quality": 90} if fmt == "JPEG" else {"optimize": False}))


def place_image(source: bytes | Path, root: Path, grid_path: str, *, link: bool = True) -> PlacedImage:
    """Decode an image, place it at ``root/grid_path`` and write its thumbnail (and view when large).

    The image is fully decoded first (a truncated or corrupt file is refused before anything is
    written). JPEGs are decoded at a reduced scale when only the thumbnail needs the pixels.

    Args:
        source: the image file, or its bytes (Hugging Face image columns).
        root: the dataset folder being written.
        grid_path: where the grid goes, relative to ``root`` (POSIX separators).
        link: hard-link a source file instead of copying it (copied when linking fails).

    Returns:
        The placed grid with its thumbnail and view paths and its size.

    Raises:
        ImageProblem: the source is missing, unreadable, or not a decodable image.
    """
    from PIL import Image, UnidentifiedImageError

    target = root / grid_path
    try:
        with pixel_limit(), Image.open(io.BytesIO(source) if isinstance(source, bytes) else source) as img:
            width, height = img.size
            fmt = str(img.format)
            large = max(width, height) > VIEW_MAX_SIDE
            if fmt == "JPEG" and not large:
                img.draft("RGB", (THUMB_MAX_SIDE, THUMB_MAX_SIDE))  # decode at 1/2..1/8 scale: enough for a thumb
            img.load()
            if img.mode not in ("RGB", "RGBA", "L", "LA"):
                img = img.convert("RGBA" if "A" in img.getbands() or "transparency" in img.info else "RGB")
            target.parent.mkdir(parents=True, exist_ok=True)
            _save_scaled(img, THUMB_MAX_SIDE, root / thumbnail_path(grid_path), "PNG")
            view = grid_path
            if large:
                view = view_path(grid_path)
                _save_scaled(img, VIEW_MAX_SIDE, root / view, "JPEG" if fmt == "JPEG" else "PNG")
    except FileNotFoundError:
        raise ImageProblem("image not found", kind="missing_image") from None
    except PermissionError as exc:
        raise ImageProblem(f"image cannot be read: {exc.strerror}") from None
    except UnidentifiedImageError:
        raise ImageProblem("not an image file Pillow can read") from None
    except Image.DecompressionBombError as exc:
        raise ImageProblem(f"image is too large to decode ({exc})") from None
    except OSError as exc:  # truncated or corrupt data
        raise ImageProblem(f"image cannot be decoded: {exc}") from None
    except (ValueError, SyntaxError) as exc:  # Pillow raises these on some corrupt headers
        raise ImageProblem(f"image cannot be decoded: {exc}") from None
    if isinstance(source, bytes):
        target.write_bytes(source)
    else:
        _link_or_copy(source, target, link=link)
    return PlacedImage(grid_path=grid_path, thumb_path=thumbnail_path(grid_path), view_path=view,
                       width=int(width), height=int(height), format=fmt, size_bytes=target.stat().st_size)


def _link_or_copy(source: Path, target: Path, *, link: bool) -> None:
    if link:
        try:
            os.link(source, target, follow_symlinks=True)
            return
        except OSError:
            pass  # another file system, or links not allowed: copy instead
    shutil.copyfile(source, target)
