"""What every part of a recording shares: the SDK import, the errors, the options, the extras a
store adds, and small conversions onto Rerun's timelines."""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from failgen_core.dataset.replay import EpisodeReplay, matrix_to_quat
from failgen_core.errors import FailAtlasError
from failgen_core.grid import ensure_grid_file

INSTALL_HINT = "Rerun is not installed: pip install 'failatlas[rerun]' (rerun-sdk==0.41.0)"
APPLICATION_ID = "failatlas"


class RerunUnavailableError(FailAtlasError, ImportError):
    """rerun-sdk is not installed."""


class ViewerUnreachableError(FailAtlasError, RuntimeError):
    """A live viewer did not take the recording in time."""


def import_rerun() -> Any:
    """The ``rerun`` module, or :class:`RerunUnavailableError` with the install command."""
    try:
        import rerun
    except ImportError as exc:
        raise RerunUnavailableError(INSTALL_HINT) from exc
    return rerun


@dataclass(frozen=True)
class CuratedQA:
    """A QA pair's effective values from the store (after corrections)."""

    label: str
    explanation: str
    failure_type: str
    review_status: str  # unreviewed, accepted, corrected, rejected
    updated_by: str | None = None
    updated_at: str | None = None


@dataclass(frozen=True)
class PredictionText:
    """One prediction run's answer for a QA pair."""

    run: str  # run name (or id)
    text: str
    label: str | None
    correct: bool | None
    scores: dict[str, float | None] = field(default_factory=dict)  # metric -> value, when scored


@dataclass(frozen=True)
class EpisodeExtras:
    """What a store adds to an episode (optional): curated labels and predictions per sub-task."""

    curated: dict[int, CuratedQA] = field(default_factory=dict)
    predictions: dict[int, list[PredictionText]] = field(default_factory=dict)


@dataclass(frozen=True)
class RerunOptions:
    """What to put into a recording."""

    jpeg_quality: int = 80  # camera images and grids are logged as JPEG
    robot_meshes: str = "collision"  # "collision" (0.4 MB), "visual" (9 MB) or "none" (link axes only)
    images: bool = True  # camera images at frames
    grids: bool = True  # QA grids on the subtask timeline


def rgba255(rgba: Sequence[float]) -> tuple[int, int, int, int]:
    """A 0..1 RGBA colour as 0..255."""
    return tuple(int(round(max(0.0, min(1.0, float(c))) * 255)) for c in rgba)  # type: ignore[return-value]


def opaque(rgb: Sequence[int], alpha: int = 255) -> tuple[int, int, int, int]:
    """A palette colour (RGB 0..255) with an alpha."""
    return (int(rgb[0]), int(rgb[1]), int(rgb[2]), int(alpha))


def quat(rot: np.ndarray) -> list[float]:
    """Rerun's quaternion (x, y, z, w) of a 3x3 rotation."""
    return [float(v) for v in matrix_to_quat(rot)]


def time_indexes(rr: Any, episode: EpisodeReplay, rows: np.ndarray | None = None) -> list[Any]:
    """The step and time columns of ``rows`` (every row by default)."""
    rows = np.arange(episode.num_steps) if rows is None else rows
    return [rr.TimeColumn("step", sequence=episode.steps[rows]),
            rr.TimeColumn("time", duration=episode.t[rows].astype(np.float64))]


def set_step(rec: Any, episode: EpisodeReplay, row: int) -> None:
    """Move the recording's step and time cursors to ``row``."""
    rec.set_time("step", sequence=int(episode.steps[row]))
    rec.set_time("time", duration=float(episode.t[row]))


def send_poses(rec: Any, rr: Any, entity: str, episode: EpisodeReplay, poses: np.ndarray) -> None:
    """(n, 4, 4) world poses of an entity on the step/time timelines."""
    rec.send_columns(entity, indexes=time_indexes(rr, episode),
                     columns=rr.Transform3D.columns(translation=poses[:, :3, 3], mat3x3=poses[:, :3, :3]))


def jpeg(rr: Any, path: Path, quality: int) -> Any:
    """An image file as a JPEG-encoded Rerun image."""
    from PIL import Image

    with Image.open(ensure_grid_file(path)) as im:
        rgb = np.asarray(im.convert("RGB"))
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="JPEG", quality=quality)
    return rr.EncodedImage(contents=buf.getvalue(), media_type="image/jpeg")
