"""The viewing layer shared by the browser explorer (:mod:`explorer.ui`) and the Rerun recordings
(:mod:`explorer.rerun`): one palette, one numbering of sub-tasks and steps, one way to pair an
episode with its nominal episode, and the robot drawn from one model.

Neither viewer defines a colour, a label format or the robot's geometry of its own: both read them
here, so what a user sees in one viewer is what they see in the other (a test compares them).
"""

from __future__ import annotations

from explorer.viewing.episodes import nominal_of, read_with_nominal
from explorer.viewing.numbering import keyframe_text, step_text, subtask_number, subtask_text
from explorer.viewing.palette import (
    DIVERGENCE_RGB,
    GHOST_RGB,
    NOMINAL_TARGET_RGB,
    PERTURBED_RGB,
    SUBTASK_RGB,
    robot_link_rgb,
    subtask_rgb,
)
from explorer.viewing.robot import RobotMesh, robot_meshes

__all__ = [
    "DIVERGENCE_RGB", "GHOST_RGB", "NOMINAL_TARGET_RGB", "PERTURBED_RGB", "SUBTASK_RGB", "RobotMesh", "keyframe_text",
    "nominal_of", "read_with_nominal", "robot_link_rgb", "robot_meshes", "step_text", "subtask_number",
    "subtask_rgb", "subtask_text",
]
