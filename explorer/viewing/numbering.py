"""How a user reads sub-tasks and steps, in every viewer: sub-tasks count from 1, as the questions
do ("sub-task 4 of 6"); steps are the simulation step numbers the dataset records.

Stored ids stay 0-based (``qa.subtask``, ``keyframe.k``); only what is shown goes through here.
"""

from __future__ import annotations

from typing import Any


def subtask_number(k: int) -> int:
    """The number a user reads for the stored sub-task index ``k`` (0-based) : ``k + 1``."""
    return int(k) + 1


def subtask_text(k: int, total: int | None = None) -> str:
    """``"sub-task 4"`` (or ``"sub-task 4 of 6"``) for the stored index ``k = 3``."""
    return f"sub-task {subtask_number(k)}" + (f" of {int(total)}" if total is not None else "")


def keyframe_text(kf: Any) -> str:
    """The label of a keyframe marker: ``"sub-task 3"``, or with its perturbation, e.g.
    ``"sub-task 3: <failure type> +4.1 cm"`` (``kf`` is a :class:`failgen_core.dataset.replay.KeyframeMarker`)."""
    base = subtask_text(kf.k)
    prefix = f"k{kf.k}"
    label = str(getattr(kf, "label", "") or "")
    detail = label[len(prefix):].strip() if label.startswith(prefix) else label.strip()
    return f"{base}: {detail}" if detail else base


def step_text(step: int) -> str:
    """``"step 439"`` for the recorded simulation step 439."""
    return f"step {int(step)}"
