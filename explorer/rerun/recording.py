"""Recordings of whole episodes: the layout, a file or a live viewer as the sink, and the
generator's per-shard recorder (``failatlas generate --rerun DIR``)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from explorer.rerun.common import (
    APPLICATION_ID,
    EpisodeExtras,
    RerunOptions,
    RerunUnavailableError,
    ViewerUnreachableError,
    import_rerun,
)
from explorer.rerun.qa import log_qa, log_scalars
from explorer.rerun.world import log_bodies, log_cameras, log_keyframes, log_paths, log_robot
from explorer.viewing.episodes import read_with_nominal
from failgen_core.dataset.replay import EpisodeReplay


def log_episode(
    rec: Any, episode: EpisodeReplay, *, nominal: EpisodeReplay | None = None,
    extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
) -> None:
    """Log one episode into a recording stream (see :mod:`explorer.rerun` for the entities).

    Args:
        rec: a ``rerun.RecordingStream``.
        episode: the episode to draw.
        nominal: its nominal source episode, for the ghost path and the divergence marker.
        extras: curated labels and predictions from a store.
        options: what to include.
    """
    rr = import_rerun()
    options = options or RerunOptions()
    extras = extras or EpisodeExtras()
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    log_robot(rec, rr, episode, options)
    log_bodies(rec, rr, episode)
    log_paths(rec, rr, episode, nominal)
    log_keyframes(rec, rr, episode)
    if options.images:
        log_cameras(rec, rr, episode, options)
    log_qa(rec, rr, episode, extras, options)
    log_scalars(rec, rr, episode)


def episode_blueprint(episode: EpisodeReplay) -> Any:
    """The layout: 3D scene and scalars left; cameras, grid and texts right; the step timeline."""
    import rerun.blueprint as rrb

    cameras = [rrb.Spatial2DView(origin=f"/world/cameras/{c}/image", name=c) for c in episode.cameras]
    texts = rrb.Tabs(*[rrb.TextDocumentView(origin=f"/{e}", name=e.split("/")[-1])
                       for e in ("qa/question", "qa/ground_truth", "qa/curated", "qa/predictions", "episode")])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="scene"),
                         rrb.TimeSeriesView(origin="/scalars", name="scalars"), row_shares=[3, 1]),
            rrb.Vertical(rrb.Horizontal(*cameras) if cameras else rrb.TextDocumentView(origin="/episode"),
                         rrb.Spatial2DView(origin="/grid", name="grid"), texts, row_shares=[1, 2, 1]),
            column_shares=[3, 2]),
        rrb.TimePanel(timeline="step"),
        collapse_panels=False,
    )


def new_recording(episode: EpisodeReplay) -> Any:
    """A recording stream for one episode (no log-time timeline, so files are reproducible)."""
    rr = import_rerun()
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=episode.episode_id)
    rec.set_log_time_enabled(False) if hasattr(rec, "set_log_time_enabled") else None
    rec.send_recording_name(f"{episode.task} seed {episode.seed} {episode.failure_type}")
    return rec


def save_episode(
    path: Path, episode: EpisodeReplay, *, nominal: EpisodeReplay | None = None,
    extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
) -> Path:
    """Write one episode's recording to ``path`` (an .rrd file) with its blueprint."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = new_recording(episode)
    rec.save(path, default_blueprint=episode_blueprint(episode))
    log_episode(rec, episode, nominal=nominal, extras=extras, options=options)
    rec.flush()
    rec.disconnect()
    return path


def stream_episode(
    episode: EpisodeReplay, *, spawn: bool = False, connect_url: str | None = None,
    nominal: EpisodeReplay | None = None, extras: EpisodeExtras | None = None, options: RerunOptions | None = None,
    timeout_s: float = 30.0,
) -> None:
    """Send one episode to a live viewer: a spawned one, or one listening at ``connect_url``.

    Raises:
        ViewerUnreachableError: the data was not delivered within ``timeout_s``.
    """
    rec = new_recording(episode)
    blueprint = episode_blueprint(episode)
    where = "the spawned viewer" if spawn else (connect_url or "the default viewer address")
    try:
        if spawn:
            rec.spawn(default_blueprint=blueprint)
        else:
            rec.connect_grpc(connect_url, default_blueprint=blueprint)
        log_episode(rec, episode, nominal=nominal, extras=extras, options=options)
        rec.flush(timeout_sec=timeout_s)
    except RerunUnavailableError:
        raise
    except Exception as exc:  # noqa: BLE001 - the SDK raises plain exceptions on sink failures
        raise ViewerUnreachableError(f"could not send episode {episode.episode_id} to {where} within "
                                     f"{timeout_s:g} s ({type(exc).__name__}: {exc})") from None


def try_save_episode(path: Path, root: Path, episode_id: str, *, shard_id: str | None = None,
                     options: RerunOptions | None = None) -> str | None:
    """Like :func:`save_episode` from a dataset folder, but never raises: returns an error text or None."""
    try:
        episode, nominal = read_with_nominal(root, episode_id, shard_id=shard_id)
        save_episode(path, episode, nominal=nominal, options=options)
        return None
    except Exception as exc:  # noqa: BLE001 - logging must never break the caller
        return f"rerun recording of {episode_id} failed: {type(exc).__name__}: {exc}"


class ShardRecorder:
    """Writes a recording per kept episode of each finished shard (``failatlas generate --rerun DIR``).

    Call :meth:`record_shard` with each finished shard id; problems are counted and printed to
    stderr, never raised.
    """

    def __init__(self, root: Path, out_dir: Path, *, options: RerunOptions | None = None) -> None:
        self.root = Path(root)
        self.out_dir = Path(out_dir)
        self.options = options
        self.written = 0
        self.failed = 0
        self.available = True
        try:
            import_rerun()
        except RerunUnavailableError as exc:
            self.available = False
            print(f"--rerun: {exc}; no recordings are written", file=sys.stderr)

    def record_shard(self, shard_id: str) -> None:
        """Write the recordings of one finished shard's episodes (never raises)."""
        if not self.available:
            return
        try:
            import pyarrow.parquet as pq

            table = pq.read_table(self.root / "shards" / shard_id / "episodes.parquet", columns=["episode_id", "task"])
            rows = table.to_pylist()
        except Exception as exc:  # noqa: BLE001
            self.failed += 1
            print(f"--rerun: cannot list the episodes of shard {shard_id}: {exc}", file=sys.stderr)
            return
        for row in rows:
            path = self.out_dir / row["task"] / f"{row['episode_id']}.rrd"
            error = try_save_episode(path, self.root, row["episode_id"], shard_id=shard_id, options=self.options)
            if error is None:
                self.written += 1
            else:
                self.failed += 1
                print(f"--rerun: {error}", file=sys.stderr)
