"""The question of a QA pair: what the grid shows and which sub-task is asked about.

The question describes the grid layout the renderer actually used (:mod:`failgen_core.grid`):
which camera each row is, top to bottom, and how columns map to time. AHA's prompt described a
row order different from its renderer's; passing the same ``camera_order`` to both avoids that.

The question carries no ``"<image>\\n"`` prefix: exporters add the image token their format needs.
"""

from __future__ import annotations

from collections.abc import Sequence

from failgen_core.qa._text import as_clause, stable_index

__all__ = ["build_question", "choose_paraphrase"]

_PARAPHRASE_SALT = "subtask-paraphrase"


def choose_paraphrase(subtask_paraphrases: Sequence[str], *, seed: int, subtask: int) -> str:
    """Pick one paraphrase of a sub-task, deterministically from (seed, subtask).

    The generator uses the same choice in the question and in the answer context, so call this
    once per sub-task and pass the result to both.

    Args:
        subtask_paraphrases: The task file's paraphrases of this sub-task (at least one).
        seed: The episode's seed.
        subtask: Sub-task index k.

    Returns:
        One of ``subtask_paraphrases``, unchanged.

    Raises:
        ValueError: No paraphrase given.
    """
    if isinstance(subtask_paraphrases, str):
        raise ValueError(
            f"subtask_paraphrases must be a sequence of strings, got the string {subtask_paraphrases!r}"
        )
    if not subtask_paraphrases:
        raise ValueError(f"sub-task {subtask} has no paraphrases")
    index = stable_index(seed=seed, subtask=subtask, count=len(subtask_paraphrases), salt=_PARAPHRASE_SALT)
    return subtask_paraphrases[index]


def _camera_words(camera: str) -> str:
    return camera.replace("_", " ").strip()


def _rows_sentence(camera_order: Sequence[str]) -> str:
    names = [_camera_words(c) for c in camera_order]
    if len(names) == 1:
        return f"It has one row, showing the {names[0]} camera."
    return f"It has {len(names)} rows, one per camera, from top to bottom: {', '.join(names)}."


def build_question(
    subtask_paraphrases: Sequence[str],
    *,
    seed: int,
    subtask: int,
    camera_order: Sequence[str],
    num_frames: int,
) -> str:
    """The question of sub-task ``subtask``'s grid.

    Args:
        subtask_paraphrases: The paraphrases of this sub-task; one is chosen with
            :func:`choose_paraphrase` (same seed and sub-task give the same choice).
        seed: The episode's seed.
        subtask: Sub-task index k (0-based); the grid shows frames 0..k+1.
        camera_order: The grid's rows, top to bottom, exactly as given to the renderer.
        num_frames: Number of grid columns, K + 1.

    Returns:
        The question text, ending with the yes/no request.

    Raises:
        ValueError: ``subtask`` out of range for ``num_frames``, no cameras, or no paraphrases.
    """
    if isinstance(camera_order, str) or not camera_order:
        raise ValueError(f"camera_order must be a non-empty sequence of camera names, got {camera_order!r}")
    if num_frames < 2:
        raise ValueError(f"num_frames must be >= 2 (K + 1 with K >= 1 sub-tasks), got {num_frames}")
    num_subtasks = num_frames - 1
    if not 0 <= subtask < num_subtasks:
        raise ValueError(
            f"subtask must be in 0..{num_subtasks - 1} for num_frames={num_frames}, got {subtask}"
        )
    clause = as_clause(choose_paraphrase(subtask_paraphrases, seed=seed, subtask=subtask))
    shown = subtask + 1  # last real frame (frame k + 1 = after sub-task k)
    last = num_frames - 1
    if shown == last:
        observed = f"All frames, 0 to {last}, have been observed."
    else:
        seen = "Frames 0 and 1 have" if shown == 1 else f"Frames 0 to {shown} have"
        if shown + 1 == last:
            future = f"the white column (frame {last}) is"
        else:
            future = f"the white columns (frames {shown + 1} to {last}) are"
        observed = f"{seen} been observed; {future} not observed yet."
    return " ".join(
        (
            "The image is a grid of camera views of a robot arm doing a manipulation task.",
            _rows_sentence(camera_order),
            f"It has {num_frames} columns, the frames in time order from left to right, numbered 0 to {last} "
            "in the top-left corner of each cell: frame 0 is the scene before the robot moved, and frame n "
            "is the scene after the robot's n-th sub-task.",
            observed,
            f"The robot has just carried out sub-task {subtask + 1} of {num_subtasks}, whose result is frame {shown}.",
            f"Did the robot successfully {clause}? Answer yes or no, and if not, explain why.",
        )
    )
