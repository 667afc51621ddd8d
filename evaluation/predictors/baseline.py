"""``baseline:PATH``: a small CNN over a grid's cells, trained from scratch on CPU.

Input of sub-task k: for every camera row, the cells of frame 0, frame k and frame k + 1 (the
sub-task's result) and the difference of the last two, down-sampled to ``cell_px``; plus the
sub-task's position (k / K, and whether it is the last). Output: one of ``yes``, ``after_failure``
(a sub-task after the failed one) or one of the 11 failure types (on the failed sub-task). The
label is "yes" for class ``yes`` and "no" otherwise; the answer is the dataset's template for
the class (:func:`evaluation.answers.template_answer`).

Training is deterministic for a seed (fixed seeds, deterministic algorithms, a fixed thread
count and data order); the checkpoint holds the weights and every setting needed to predict.
"""

from __future__ import annotations

import hashlib
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from evaluation.answers import template_answer
from evaluation.items import EvalItem, EvaluationError
from evaluation.parsing import parse_label
from evaluation.predictors.base import PredictOutcome
from evaluation.predictors.grid_layout import GridLayout, GridLayoutError, grid_layout
from failgen_core.dataset.vocabulary import FAILURE_TYPES
from failgen_core.grid import ensure_grid_file
from failgen_core.qa.templates import TemplateSet
from store.predictions import PredictionRecord

__all__ = ["CLASSES", "BaselineSettings", "BaselinePredictor", "CameraCountError", "TrainReport", "class_probabilities",
           "fit_network", "grid_embeddings", "grid_features", "item_layout", "item_tensors", "train_baseline",
           "training_classes"]

CLASSES: tuple[str, ...] = ("yes", "after_failure", *FAILURE_TYPES)
_SUBTASK_RE = re.compile(r"sub-task (\d+) of (\d+)")


@dataclass(frozen=True)
class BaselineSettings:
    """Training settings; stored in the checkpoint."""

    epochs: int = 8  # passes over the training items
    seed: int = 0  # seeds weights, data order and augmentation
    cell_px: int = 24  # cells are down-sampled to this size
    batch_size: int = 64  # items per step
    lr: float = 2e-3  # AdamW learning rate
    weight_decay: float = 1e-4  # AdamW weight decay
    width: int = 16  # channels of the first conv layer
    class_weight_power: float = 0.75  # loss weight of a class = (items / class items) ** power (README: 0.5 vs 1.0)
    threads: int = 1  # torch CPU threads (fixed: results depend on it; 1 was fastest on 2 busy cores)


@dataclass(frozen=True)
class TrainReport:
    """What training did."""

    path: Path  # the checkpoint written
    items: int  # training items
    epochs: int
    seconds: float  # wall time of training (features included)
    final_loss: float  # mean loss of the last epoch
    train_accuracy: float  # class accuracy on the training items after the last epoch
    class_counts: dict[str, int]  # training items per class


def _subtask_position(item: EvalItem) -> tuple[float, float]:
    match = _SUBTASK_RE.search(item.question)
    if match:
        k, total = int(match.group(1)), int(match.group(2))
    else:
        k, total = item.subtask + 1, max(item.subtask + 1, 1)
    return k / max(total, 1), float(k == total)


class CameraCountError(GridLayoutError):
    """A model asked to read grids of another number of cameras than it was trained on."""


def _frames_hint(item: EvalItem) -> int | None:
    """The grid's columns the question states (K + 1 for "sub-task k of K"), for generated grids only.

    An imported question may count sub-tasks of its own; its grid's columns are read from the image.
    """
    match = _SUBTASK_RE.search(item.question) if item.camera_order else None
    return int(match.group(2)) + 1 if match else None


def item_layout(item: EvalItem, grid: np.ndarray) -> GridLayout:
    """The cells of an item's grid: camera rows and frames from the dataset when it says, else from the image."""
    return grid_layout(grid, rows=len(item.camera_order) or None, columns=_frames_hint(item),
                       where=f"QA {item.qa_id}: grid {item.image_path}")


def grid_features(item: EvalItem, *, cell_px: int, rows: int | None = None) -> np.ndarray:
    """The CNN input of one item: (rows * 12, cell_px, cell_px) uint8 (frames 0, k, k+1 and |k+1 - k|).

    The cells are found by :func:`item_layout` (any cell size and aspect, separators of any width
    and colour) and resized to ``cell_px`` x ``cell_px``.

    Args:
        item: the QA item.
        cell_px: the model's cell size.
        rows: the camera rows the model reads; None for any.

    Raises:
        EvaluationError: the grid image is missing or unreadable.
        GridLayoutError: its cells cannot be found, or it has another number of camera rows than ``rows``.
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(ensure_grid_file(item.image_path)) as img:
            grid = np.asarray(img.convert("RGB"))
    except (OSError, UnidentifiedImageError) as exc:
        raise EvaluationError(f"QA {item.qa_id}: cannot read grid image {item.image_path}: {exc}") from None
    layout = item_layout(item, grid)
    if rows is not None and layout.rows.count != rows:
        raise CameraCountError(f"QA {item.qa_id}: grid {item.image_path} has {layout.rows.count} camera row(s); "
                               f"the model reads grids of {rows}")
    if layout.columns.count < 2:
        raise GridLayoutError(f"QA {item.qa_id}: grid {item.image_path} shows {layout.columns.count} frame; a grid "
                              "needs frame 0 and the sub-task's frames (columns separated by uniform lines)")
    k = min(item.subtask, layout.columns.count - 2)
    # Drop the separators, then shrink the whole grid at once (one box filter per item).
    rl, cl = layout.rows, layout.columns
    keep_y = np.concatenate([np.arange(rl.start(r), rl.start(r) + rl.cell) for r in range(rl.count)])
    keep_x = np.concatenate([np.arange(cl.start(f), cl.start(f) + cl.cell) for f in (0, k, k + 1)])
    cells = np.ascontiguousarray(grid[np.ix_(keep_y, keep_x)])
    n_rows = rl.count
    small = np.asarray(Image.fromarray(cells).resize((3 * cell_px, n_rows * cell_px), Image.BOX), dtype=np.int16)
    planes = []
    for r in range(n_rows):
        row = small[r * cell_px : (r + 1) * cell_px]
        frames = [row[:, i * cell_px : (i + 1) * cell_px] for i in range(3)]
        for c in (*frames, np.abs(frames[2] - frames[1])):
            planes.append(c.transpose(2, 0, 1).astype(np.uint8))
    return np.concatenate(planes, axis=0)


def _network(in_channels: int, width: int, classes: int) -> Any:
    import torch
    from torch import nn

    class GridNet(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            w = width
            self.features = nn.Sequential(
                nn.Conv2d(in_channels, w, 3, padding=1), nn.BatchNorm2d(w), nn.ReLU(), nn.MaxPool2d(2),
                nn.Conv2d(w, 2 * w, 3, padding=1), nn.BatchNorm2d(2 * w), nn.ReLU(), nn.MaxPool2d(2),
                nn.Conv2d(2 * w, 4 * w, 3, padding=1), nn.BatchNorm2d(4 * w), nn.ReLU(), nn.MaxPool2d(2),
                nn.Conv2d(4 * w, 4 * w, 3, padding=1), nn.BatchNorm2d(4 * w), nn.ReLU(),
                nn.AdaptiveAvgPool2d(1), nn.Flatten(),
            )
            self.head = nn.Sequential(nn.Linear(4 * w + 2, 4 * w), nn.ReLU(), nn.Dropout(0.2), nn.Linear(4 * w, classes))

        def forward(self, x: torch.Tensor, pos: torch.Tensor) -> torch.Tensor:
            return self.head(torch.cat([self.features(x), pos], dim=1))

    return GridNet()


def _tensors(items: Sequence[EvalItem], cell_px: int, progress: Callable[[int], None] | None = None,
             rows: int | None = None) -> tuple[Any, Any]:
    import torch

    feats, pos = [], []
    for i, item in enumerate(items):
        feats.append(grid_features(item, cell_px=cell_px, rows=rows))
        pos.append(_subtask_position(item))
        if progress is not None:
            progress(i + 1)
    counts = sorted({f.shape[0] // 12 for f in feats})
    if len(counts) > 1:
        raise GridLayoutError(f"grids of different camera counts in one set ({', '.join(map(str, counts))} rows): "
                              "train and predict on data of one camera set")
    return torch.from_numpy(np.stack(feats)), torch.tensor(pos, dtype=torch.float32)


def _training_class(item: EvalItem) -> str:
    """The class an item is learnt as; a failure of unknown type (imported data) is the generic "no" class."""
    target = item.target_class
    return target if target in CLASSES else "after_failure"


def _seed_everything(seed: int, threads: int) -> None:
    import random

    import torch

    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)


def fit_network(x: Any, pos: Any, y: Any, *, settings: BaselineSettings = BaselineSettings(),
                progress: bool = False) -> tuple[Any, float, Any]:
    """Train a fresh network on feature tensors (from :func:`item_tensors`) and class indices.

    Seeds everything from ``settings.seed`` first, so the same tensors give the same weights.

    Returns:
        The trained network (in eval mode), the mean loss of the last epoch and the class counts.
    """
    import torch
    from torch import nn

    _seed_everything(settings.seed, settings.threads)
    n = int(x.shape[0])
    counts = torch.bincount(y, minlength=len(CLASSES)).float()
    # Inverse-frequency class weights (to a power): the 11 failure types are rare next to yes / after_failure.
    weights = torch.where(counts > 0, (counts.sum() / counts.clamp(min=1)) ** settings.class_weight_power,
                          torch.zeros_like(counts))
    weights = weights / weights[counts > 0].mean()
    model = _network(x.shape[1], settings.width, len(CLASSES))
    optim = torch.optim.AdamW(model.parameters(), lr=settings.lr, weight_decay=settings.weight_decay)
    steps = settings.epochs * ((n + settings.batch_size - 1) // settings.batch_size)
    sched = torch.optim.lr_scheduler.OneCycleLR(optim, max_lr=settings.lr, total_steps=max(steps, 1))
    loss_fn = nn.CrossEntropyLoss(weight=weights, label_smoothing=0.05)
    gen = torch.Generator().manual_seed(settings.seed)
    epochs: Any = range(settings.epochs)
    if progress:
        from tqdm import tqdm

        epochs = tqdm(epochs, desc="train", unit="epoch")
    last_loss = float("nan")
    for _ in epochs:
        model.train()
        order = torch.randperm(n, generator=gen)
        total, seen = 0.0, 0
        for start_ix in range(0, n, settings.batch_size):
            idx = order[start_ix : start_ix + settings.batch_size]
            xb = x[idx].float() / 255.0
            if torch.rand(1, generator=gen).item() < 0.5:  # mirror augmentation (scenes are near-symmetric)
                xb = xb.flip(3)
            logits = model(xb, pos[idx])
            loss = loss_fn(logits, y[idx])
            optim.zero_grad()
            loss.backward()
            optim.step()
            sched.step()
            total += float(loss.detach()) * len(idx)
            seen += len(idx)
        last_loss = total / max(seen, 1)
        if progress and hasattr(epochs, "set_postfix"):
            epochs.set_postfix(loss=f"{last_loss:.3f}")
    model.eval()
    return model, last_loss, counts


def class_probabilities(model: Any, x: Any, pos: Any, *, batch: int = 256) -> np.ndarray:
    """Softmax probabilities of :data:`CLASSES` for each item, shape (items, classes)."""
    import torch

    model.eval()
    with torch.no_grad():
        parts = [torch.softmax(model(x[i : i + batch].float() / 255.0, pos[i : i + batch]), dim=1)
                 for i in range(0, int(x.shape[0]), batch)]
    return torch.cat(parts).numpy() if parts else np.zeros((0, len(CLASSES)), dtype=np.float32)


def grid_embeddings(model: Any, x: Any, *, batch: int = 256) -> np.ndarray:
    """The network's pooled convolutional features of each item's cells (its grid encoder), L2-normalised."""
    import torch

    model.eval()
    with torch.no_grad():
        parts = [model.features(x[i : i + batch].float() / 255.0) for i in range(0, int(x.shape[0]), batch)]
    if not parts:
        return np.zeros((0, 4 * BaselineSettings().width), dtype=np.float32)
    out = torch.cat(parts).numpy().astype(np.float32)
    return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-12)


def item_tensors(items: Sequence[EvalItem], *, cell_px: int, progress: Callable[[int], None] | None = None,
                 rows: int | None = None) -> tuple[Any, Any]:
    """The network inputs of ``items``: cell planes (uint8) and sub-task positions (see :func:`grid_features`)."""
    return _tensors(items, cell_px, progress, rows)


def training_classes(items: Sequence[EvalItem]) -> Any:
    """The class index (into :data:`CLASSES`) each item is learnt as, as a tensor."""
    import torch

    return torch.tensor([CLASSES.index(_training_class(it)) for it in items], dtype=torch.long)


def train_baseline(
    items: Sequence[EvalItem], out: str | Path, *, settings: BaselineSettings = BaselineSettings(),
    templates_name: str = "default", split: str | None = None, progress: bool = False,
) -> TrainReport:
    """Train the baseline on ``items`` and write a checkpoint to ``out``.

    Raises:
        EvaluationError: no items, or unreadable grid images.
    """
    import torch

    if not items:
        raise EvaluationError("no training items: the split part is empty")
    start = time.perf_counter()
    _seed_everything(settings.seed, settings.threads)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(items), desc="grids", unit="item")
    x, pos = _tensors(items, settings.cell_px, (lambda n: bar.update(1)) if bar else None)
    if bar:
        bar.close()
    y = torch.tensor([CLASSES.index(_training_class(it)) for it in items], dtype=torch.long)
    model, last_loss, counts = fit_network(x, pos, y, settings=settings, progress=progress)
    pred = class_probabilities(model, x, pos).argmax(1)
    pred = torch.from_numpy(pred)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    class_counts = {c: int(counts[i]) for i, c in enumerate(CLASSES)}
    checkpoint = {
        "format": "failatlas-baseline-v1",
        "state_dict": model.state_dict(),
        "settings": asdict(settings),
        "classes": list(CLASSES),
        "in_channels": int(x.shape[1]),
        "rows": int(x.shape[1]) // 12,
        "cameras": list(items[0].camera_order),
        "trained_on": {"split": split, "items": len(items), "class_counts": class_counts,
                       "tasks": sorted({it.task for it in items}), "templates": templates_name},
    }
    tmp = out.with_name(out.name + ".tmp")
    torch.save(checkpoint, tmp)
    tmp.replace(out)
    return TrainReport(
        path=out, items=len(items), epochs=settings.epochs, seconds=time.perf_counter() - start,
        final_loss=last_loss, train_accuracy=float((pred == y).float().mean()), class_counts=class_counts,
    )


class BaselinePredictor:
    """Answers with a trained baseline checkpoint."""

    def __init__(self, path: str | Path, *, templates: TemplateSet) -> None:
        import torch

        self.path = Path(path)
        self.spec = f"baseline:{path}"
        if not self.path.is_file():
            raise EvaluationError(f"baseline checkpoint {self.path} does not exist (train it with train-baseline)")
        try:
            ckpt = torch.load(self.path, map_location="cpu", weights_only=True)
        except Exception as exc:  # noqa: BLE001 - any unreadable file is reported the same way
            raise EvaluationError(f"cannot read baseline checkpoint {self.path}: {exc}") from None
        if not isinstance(ckpt, dict) or ckpt.get("format") != "failatlas-baseline-v1":
            raise EvaluationError(f"{self.path} is not a FailAtlas baseline checkpoint")
        self.settings = BaselineSettings(**ckpt["settings"])
        self.classes = tuple(ckpt["classes"])
        self.trained_on = ckpt.get("trained_on", {})
        self.in_channels = int(ckpt["in_channels"])
        self.rows = self.in_channels // 12  # 4 planes of 3 colours per camera row
        self.cameras = tuple(ckpt.get("cameras") or ())
        self.model = _network(self.in_channels, self.settings.width, len(self.classes))
        self.model.load_state_dict(ckpt["state_dict"])
        self.model.eval()
        self.templates = templates

    def identity(self) -> tuple[str, dict[str, Any]]:
        """The checkpoint name and digest; the training settings."""
        digest = hashlib.sha256(self.path.read_bytes()).hexdigest()[:16]
        return f"baseline {self.path.name} sha256:{digest}", {
            "checkpoint": str(self.path.resolve()), "training": asdict(self.settings), "trained_on": self.trained_on,
            "templates": self.templates.name,
        }

    def _refuse_other_cameras(self, items: Sequence[EvalItem]) -> None:
        """Raise CameraCountError on the first item whose dataset names another number of cameras."""
        for item in items:
            if item.camera_order and len(item.camera_order) != self.rows:
                raise CameraCountError(self._camera_message(item, len(item.camera_order),
                                                            f" ({', '.join(item.camera_order)})"))

    def _camera_message(self, item: EvalItem, found: int, names: str = "") -> str:
        trained = f" ({', '.join(self.cameras)})" if self.cameras else ""
        return (f"baseline checkpoint {self.path.name} reads grids of {self.rows} camera row(s){trained}; QA "
                f"{item.qa_id} has {found}{names}: train a baseline on data of this camera set (failatlas train-baseline)")

    def classify(self, items: Sequence[EvalItem], *, batch: int = 128) -> list[str]:
        """The predicted class of each item.

        Raises:
            CameraCountError: the data has another number of cameras than the checkpoint was trained on.
            GridLayoutError: a grid whose cells cannot be found.
        """
        import torch

        self._refuse_other_cameras(items)
        torch.set_num_threads(self.settings.threads)
        out: list[str] = []
        with torch.no_grad():
            for i in range(0, len(items), batch):
                try:
                    x, pos = _tensors(items[i : i + batch], self.settings.cell_px, rows=self.rows)
                except CameraCountError as exc:  # rows read from an image whose dataset names no cameras
                    raise CameraCountError(f"baseline checkpoint {self.path.name}: {exc}: train a baseline on "
                                           "data of this camera set (failatlas train-baseline)") from None
                out.extend(self.classes[j] for j in self.model(x.float() / 255.0, pos).argmax(1).tolist())
        return out

    def predict(self, items: Sequence[EvalItem], *, progress: bool = False) -> PredictOutcome:
        """Classify the items and answer with the template of the predicted class."""
        predictions = []
        for item, cls in zip(items, self.classify(items), strict=True):
            text = template_answer(self.templates, cls, item.question)
            predictions.append(PredictionRecord(item.qa_id, text, parse_label(text),
                                                cls if cls in FAILURE_TYPES else None))
        return PredictOutcome(predictions=predictions, counts={"predicted": len(predictions)})
