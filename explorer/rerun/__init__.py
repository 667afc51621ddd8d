"""Rerun recordings of episodes: a thin drawer over the replay model (:mod:`failgen_core.dataset.replay`),
in the colours, numbering and robot of the viewing layer (:mod:`explorer.viewing`) that the
browser explorer uses too.

One recording per episode (``application_id="failatlas"``, ``recording_id`` = the episode id), on a
``step`` timeline (simulation step) and a ``time`` timeline (seconds); grids and QA texts also on a
``subtask`` timeline. Entities (:mod:`explorer.rerun.world`, :mod:`explorer.rerun.qa`):

- ``world/robot/<link>``: the Panda's link poses per step (forward kinematics of the recorded joint
  positions), each with its meshes (collision meshes by default: 0.4 MB instead of 9 MB).
- ``world/table``, ``world/bodies/<body>/<link>``: boxes / cylinders / spheres of every object and
  fixture link, posed per step (fixture joints applied).
- ``world/ee``: the end-effector pose per step; ``world/ee_path``: its path, coloured by sub-task;
  ``world/nominal/ee_path``: the nominal episode's path as a faint ghost and where the two diverge.
- ``world/keyframes/k<k>``: keyframe targets (perturbed ones red, labelled with type and
  parameters, the nominal target beside them).
- ``world/cameras/<camera>``: each camera's pose at every frame; ``.../image``: its pinhole and its JPEG
  image at every frame.
- ``grid``: the QA grid of each sub-task; ``qa/question``, ``qa/ground_truth``, ``qa/curated``,
  ``qa/predictions``: text documents per sub-task; ``episode``: the episode's metadata.
- ``scalars/...``: gripper opening and command, joint positions, the held body when recorded.

``rerun-sdk`` is an optional dependency (``pip install 'failatlas[rerun]'``); it is imported by the
functions here, never at package import. Writing never raises into a caller that asks it not to
(:func:`try_save_episode`), e.g. the generator's ``--rerun`` recordings.
"""

from __future__ import annotations

from explorer.rerun.common import (
    APPLICATION_ID,
    INSTALL_HINT,
    CuratedQA,
    EpisodeExtras,
    PredictionText,
    RerunOptions,
    RerunUnavailableError,
    ViewerUnreachableError,
    import_rerun,
)
from explorer.rerun.recording import (
    ShardRecorder,
    episode_blueprint,
    log_episode,
    new_recording,
    save_episode,
    stream_episode,
    try_save_episode,
)
from explorer.viewing.episodes import read_with_nominal

__all__ = [
    "APPLICATION_ID", "CuratedQA", "EpisodeExtras", "INSTALL_HINT", "PredictionText", "RerunOptions",
    "RerunUnavailableError", "ShardRecorder", "ViewerUnreachableError", "episode_blueprint", "import_rerun",
    "log_episode", "new_recording", "read_with_nominal", "save_episode", "stream_episode", "try_save_episode",
]
