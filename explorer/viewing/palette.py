"""The one palette of both viewers (RGB 0..255): sub-tasks, the perturbed keyframe, the nominal
ghost, the divergence marker and the robot's links.

Sub-task ``k`` (0-based, as stored) has colour ``SUBTASK_RGB[k % len(SUBTASK_RGB)]`` on the
end-effector path and on its keyframe marker, in the browser and in Rerun alike.
"""

from __future__ import annotations

SUBTASK_RGB: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180), (44, 160, 44), (255, 127, 14), (148, 103, 189), (140, 86, 75), (23, 190, 207),
    (188, 189, 34), (227, 119, 194),
)
PERTURBED_RGB = (230, 40, 40)  # the keyframe the failure perturbed, and its offset line
NOMINAL_TARGET_RGB = (30, 170, 60)  # where the perturbed keyframe would have gone
GHOST_RGB = (150, 150, 150)  # the nominal episode's path
GHOST_ALPHA = 110  # its opacity where a viewer takes one (0..255)
DIVERGENCE_RGB = (255, 200, 0)  # where the failure leaves the nominal path
CAMERA_RGB = (60, 60, 60)  # camera frustums
ROBOT_HAND_RGB = (60, 60, 60)  # the hand and the fingers
ROBOT_ARM_RGB = (235, 235, 235)  # every other link


def subtask_rgb(k: int) -> tuple[int, int, int]:
    """The colour of sub-task ``k`` (0-based)."""
    return SUBTASK_RGB[int(k) % len(SUBTASK_RGB)]


def robot_link_rgb(link: str) -> tuple[int, int, int]:
    """The colour of one Panda link: the hand and fingers dark, the arm light."""
    return ROBOT_HAND_RGB if "finger" in link or link == "panda_hand" else ROBOT_ARM_RGB
