"""``failatlas rerun``: write episodes as Rerun recordings (.rrd) or send them to a live viewer."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from explorer.commands.errors import UserError, fail, open_store, store_path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``rerun`` verb."""
    p = sub.add_parser("rerun", help="write episodes as Rerun recordings (.rrd) or send them to a viewer")
    p.add_argument("root", type=Path, help="dataset folder (holds dataset.json and shards/)")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--episode", action="append", metavar="ID", help="episode id (repeat for several)")
    which.add_argument("--where", metavar="SQL", help='condition on the store\'s episode table, e.g. '
                                                      '"task = \'open_drawer\' AND failure_type <> \'none\'"')
    sink = p.add_mutually_exclusive_group(required=True)
    sink.add_argument("--out", type=Path, help="FILE.rrd for one episode, or a folder (one ID.rrd per episode)")
    sink.add_argument("--spawn", action="store_true", help="start a Rerun viewer and stream to it")
    sink.add_argument("--connect", metavar="URL", help="stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy")
    p.add_argument("--store", type=Path, default=None,
                   help="store for curated labels, predictions and --where (default: ROOT/store.duckdb if present)")
    p.add_argument("--no-store", action="store_true", help="use the dataset folder only (generated labels)")
    p.add_argument("--limit", type=int, default=200, help="at most this many episodes for --where (default 200)")
    p.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for a live viewer (default 30)")
    p.add_argument("--jpeg-quality", type=int, default=80, help="JPEG quality of camera images (default 80)")
    p.add_argument("--robot-meshes", default="collision", choices=("collision", "visual", "none"),
                   help="Panda meshes: collision (0.4 MB, default), visual (9 MB) or none")
    p.set_defaults(func=cmd_rerun)


def _open_store(args: argparse.Namespace, *, required: bool) -> tuple[Any, str | None]:
    """The store (read only by this verb) or None, and a warning when it could not be used."""
    if args.no_store:
        return None, None
    from store import StoreError

    if not store_path(args.root, args.store).exists() and not required and args.store is None:
        return None, None
    try:
        return open_store(args.root, args.store), None
    except UserError as exc:
        raise LookupError(str(exc)) from None
    except StoreError as exc:
        if required:
            raise LookupError(str(exc)) from None
        return None, f"store not used ({exc}); showing generated labels"


def _extras(store: Any, episode: Any) -> Any:
    from explorer.rerun import CuratedQA, EpisodeExtras, PredictionText

    curated, predictions = {}, {}
    for item in episode.qa:
        row = store.qa(item.qa_id)
        if row is not None:
            curated[item.subtask] = CuratedQA(
                label=row["label"], explanation=row["explanation"], failure_type=row["failure_type"],
                review_status=row["review_status"], updated_by=row.get("updated_by"),
                updated_at=str(row["updated_at"]) if row.get("updated_at") is not None else None)
        # With the evaluation tables, qa_predictions adds each run's scores; else plain predictions.
        rows = store.qa_predictions(item.qa_id) if hasattr(store, "qa_predictions") else store.predictions(item.qa_id)
        preds = [PredictionText(run=p.get("run_name") or p["run_id"], text=p.get("text") or "",
                                label=p.get("label"), correct=p.get("correct"), scores=dict(p.get("scores") or {}))
                 for p in rows]
        if preds:
            predictions[item.subtask] = preds
    return EpisodeExtras(curated=curated, predictions=predictions)


def _targets(args: argparse.Namespace, store: Any) -> list[tuple[str, str | None]]:
    if args.episode:
        if store is None:
            return [(e, None) for e in args.episode]
        found = [(e, store.episode(e)) for e in args.episode]  # the store knows the shard: no folder scan
        return [(e, row.get("shard_id") if row else None) for e, row in found]
    result = store.sql(f"SELECT episode_id, shard_id FROM episode WHERE ({args.where}) ORDER BY episode_id "
                       f"LIMIT {int(args.limit)}")
    return [(row[0], row[1]) for row in result.rows]


def cmd_rerun(args: argparse.Namespace) -> int:
    """Write or stream the chosen episodes."""
    from explorer.rerun import RerunOptions, RerunUnavailableError, import_rerun

    try:
        import_rerun()
    except RerunUnavailableError as exc:
        return fail(str(exc))
    if not (args.root / "shards").is_dir():
        return fail(f"{args.root} is not a dataset folder (no shards/ inside)")
    if not 1 <= args.jpeg_quality <= 100 or args.limit < 1:
        return fail("--jpeg-quality must be within 1..100 and --limit >= 1")
    try:
        store, warning = _open_store(args, required=args.where is not None)
    except LookupError as exc:
        return fail(str(exc))
    if warning:
        print(f"failatlas: warning: {warning}", file=sys.stderr)
    try:
        return _run(args, store, RerunOptions(jpeg_quality=args.jpeg_quality, robot_meshes=args.robot_meshes))
    finally:
        if store is not None:
            store.close()


def _run(args: argparse.Namespace, store: Any, options: Any) -> int:
    import duckdb

    from explorer.rerun import ViewerUnreachableError, read_with_nominal, save_episode, stream_episode
    from failgen_core.dataset.replay import ReplayError

    try:
        targets = _targets(args, store)
    except (duckdb.Error, ValueError) as exc:
        return fail(f"--where: {exc}")
    if not targets:
        return fail(f"no episode matches --where {args.where!r}")
    if args.where is not None and len(targets) == args.limit:
        print(f"failatlas: warning: writing the first {args.limit} matching episodes; raise --limit for more",
              file=sys.stderr)
    out: Path | None = args.out
    folder = out is not None and (len(targets) > 1 or out.suffix != ".rrd" or out.is_dir())
    if out is not None and len(targets) > 1 and out.suffix == ".rrd" and not out.is_dir():
        return fail(f"--out {out}: {len(targets)} episodes need a folder (one recording each), not one .rrd file")
    if folder and out is not None and out.exists() and not out.is_dir():
        return fail(f"--out {out} exists and is not a folder")
    total_bytes, written = 0, 0
    for episode_id, shard_id in targets:
        try:
            episode, nominal = read_with_nominal(args.root, episode_id, shard_id=shard_id)
        except ReplayError as exc:
            return fail(str(exc))
        extras = _extras(store, episode) if store is not None else None
        if out is None:
            try:
                stream_episode(episode, spawn=args.spawn, connect_url=args.connect, nominal=nominal, extras=extras,
                               options=options, timeout_s=args.timeout)
            except ViewerUnreachableError as exc:
                return fail(str(exc))
            print(f"sent {episode_id} ({episode.task}, {episode.failure_type})")
            written += 1
            continue
        path = out / f"{episode_id}.rrd" if folder else out
        try:
            save_episode(path, episode, nominal=nominal, extras=extras, options=options)
        except OSError as exc:
            return fail(f"cannot write {path}: {exc}")
        size = path.stat().st_size
        total_bytes += size
        written += 1
        print(f"{path}  {episode.task} {episode.failure_type}  {size / 1e6:.2f} MB")
    where = f" to {out}" if out is not None else ""
    print(f"wrote {written} recording(s){where}, {total_bytes / 1e6:.2f} MB" if out is not None
          else f"streamed {written} recording(s)")
    return 0
