"""Which episodes a viewer draws together: a failure episode and its nominal (unperturbed) episode.

Both viewers pair the same way: the nominal episode is the one the failure episode names as its
``source_episode_id``; a nominal episode, or one whose nominal cannot be read, is drawn alone.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from failgen_core.dataset.replay import EpisodeReplay, read_episode


def nominal_of(episode: EpisodeReplay, read: Callable[[str], EpisodeReplay | None]) -> EpisodeReplay | None:
    """The nominal episode drawn beside ``episode``: ``read(source_episode_id)``, or None for a nominal
    episode (or when ``read`` returns None or raises :class:`ReplayError`)."""
    if not episode.source_episode_id:
        return None
    try:
        return read(episode.source_episode_id)
    except ValueError:  # a ReplayError: the failure is still drawn, alone
        return None


def read_with_nominal(root: Path, episode_id: str, *, shard_id: str | None = None
                      ) -> tuple[EpisodeReplay, EpisodeReplay | None]:
    """An episode of a dataset folder and its nominal episode (see :func:`nominal_of`).

    Raises:
        ReplayError: the episode itself cannot be read.
    """
    episode = read_episode(root, episode_id, shard_id=shard_id)
    # the generator writes a failure episode into its nominal episode's shard
    return episode, nominal_of(episode, lambda other: read_episode(root, other, shard_id=episode.shard_id))
