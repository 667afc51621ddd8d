"""The yes/no label of a QA pair and how an answer text is read back as a label."""

from __future__ import annotations

__all__ = ["answer_label", "label_for"]


def label_for(subtask: int, failed_subtask: int | None) -> str:
    """The label of sub-task ``subtask`` of an episode.

    Every sub-task at or after the failed one is "no" (a failure is not undone later); the ones
    before it, and all sub-tasks of a nominal episode, are "yes".

    Args:
        subtask: Sub-task index k (0-based).
        failed_subtask: First failed sub-task of the episode, ``None`` for a nominal episode.

    Returns:
        ``"yes"`` or ``"no"``.
    """
    if subtask < 0:
        raise ValueError(f"subtask must be >= 0, got {subtask}")
    if failed_subtask is not None and subtask >= failed_subtask:
        return "no"
    return "yes"


def answer_label(text: str) -> str:
    """Read the label of an answer the way AHA's evaluation does.

    The label is the text before the first comma, stripped of white space and lower-cased.
    "No, the gripper ..." reads "no" and "Yes, ..." or "Yes" read "yes", but "Yes." reads
    "yes." and so would count as neither: every template of a template set is checked
    against this rule when it is loaded.

    Args:
        text: An answer text.

    Returns:
        The word before the first comma, lower-cased (not necessarily "yes" or "no").
    """
    return text.split(",", 1)[0].strip().lower()
