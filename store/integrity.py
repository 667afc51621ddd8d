"""One integrity rule for a dataset's images, used by ``check``, the exports and every other reader.

A grid's writer records the checksum of the file it wrote (``qa.grid_sha256``,
:func:`failgen_core.dataset.records.image_checksum`). A reader that is about to ship or show the image:

* ``quick`` (the default): the file must exist, a PNG must start with the PNG signature and end
  with the end marker, and when a checksum was recorded the file's bytes must match it. Nothing
  is decoded: a body damaged after it was written fails the checksum, not a decoder.
  Without a checksum (datasets written before it was recorded) a PNG gets only the signature /
  end-marker check and another format is decoded with Pillow, as before.
* ``full``: the same, and the image is decoded.
* ``skip``: nothing is checked.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from failgen_core.dataset.records import image_checksum
from failgen_core.grid import ensure_grid_file

__all__ = ["IMAGE_CHECK_MODES", "IMAGE_PROBLEM_KINDS", "ImageProblem", "check_image"]

IMAGE_CHECK_MODES = ("quick", "full", "skip")
# Why an image is not usable: absent, not a readable image, or not the bytes its writer recorded.
IMAGE_PROBLEM_KINDS = ("missing", "unreadable", "checksum")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_TRAILER = b"IEND\xaeB`\x82"


@dataclass(frozen=True)
class ImageProblem:
    """Why an image cannot be used."""

    kind: str  # one of IMAGE_PROBLEM_KINDS
    message: str  # for people: what is wrong with the file

    @property
    def rule(self) -> str:
        """The ``check`` rule that reports it: ``grid_missing`` or ``grid_unreadable``."""
        return "grid_missing" if self.kind == "missing" else "grid_unreadable"


def _png_shape(head: bytes, tail: bytes) -> ImageProblem | None:
    if head != PNG_SIGNATURE:
        return ImageProblem("unreadable", "grid image is not a PNG file")
    if tail != PNG_TRAILER:
        return ImageProblem("unreadable", "grid image is truncated (no PNG end marker)")
    return None


def _decode(path: Path) -> ImageProblem | None:
    from PIL import Image

    try:
        with Image.open(path) as img:
            img.load()
    except OSError as exc:
        return ImageProblem("unreadable", f"grid image cannot be read: {exc}")
    except Exception as exc:  # noqa: BLE001 - Pillow raises many types on corrupt data
        return ImageProblem("unreadable", f"grid image cannot be decoded: {type(exc).__name__}")
    return None


def check_image(path: Path, mode: str = "quick", *, sha256: str | None = None) -> ImageProblem | None:
    """What is wrong with an image file under the integrity rule (see the module docstring), or None.

    Args:
        path: the file.
        mode: ``quick``, ``full`` or ``skip``.
        sha256: the checksum its writer recorded; None when none was.

    Returns:
        The problem, or None when the image may be used.
    """
    if mode == "skip":
        return None
    path = ensure_grid_file(path)  # a composed grid evicted since its path was resolved
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        return ImageProblem("missing", "grid image not found")
    except OSError as exc:
        return ImageProblem("unreadable", f"grid image cannot be read: {exc.strerror or exc}")
    is_png = path.suffix.lower() == ".png"
    try:
        if sha256:
            data = path.read_bytes()
            if is_png and (problem := _png_shape(data[:8], data[-8:])) is not None:
                return problem
            if image_checksum(data) != sha256:
                return ImageProblem("checksum", "grid image does not match the checksum recorded when it was written "
                                                "(damaged or replaced since); regenerate or re-import it")
        elif is_png:
            with open(path, "rb") as fh:
                head = fh.read(8)
                fh.seek(max(size - 8, 0))
                tail = fh.read(8)
            if (problem := _png_shape(head, tail)) is not None or mode == "quick":
                return problem
    except FileNotFoundError:  # removed since the stat
        return ImageProblem("missing", "grid image not found")
    except OSError as exc:
        return ImageProblem("unreadable", f"grid image cannot be read: {exc.strerror or exc}")
    if mode == "full" or not sha256:  # without a checksum, an image that is not a PNG is decoded
        return _decode(path)
    return None
