"""The verified generation pipeline (FailGen): plan, shards, workers, resume.

Plan = tasks x seeds; one shard per (task, seed) holds the nominal episode and every failure
variant of the task's failure config (types x allowed keyframes) for that seed, so that every
failure episode links to its nominal episode in the same shard. A failure episode is kept only if
the task predicate is false after the rollout plus settling; the nominal must succeed or the
shard's failures are not attempted. Discarded attempts are counted per (type, keyframe, reason).

A shard is written under a temporary name and renamed when complete
(:mod:`failgen_core.dataset.shards`); a finished shard is skipped on rerun. Ids are digests of
the task, seed, failure spec and generator version.

Modules by job: :mod:`.options` (what is asked, the shard job), :mod:`.plan` (jobs, checks, the
dataset folder), :mod:`.resources` (what a worker builds once), :mod:`.shard` (one shard's
rollouts), :mod:`.keep` (rendering and records of a kept episode), :mod:`.run` (the whole run).
"""

from __future__ import annotations

from failgen_core.generation.options import DEFAULT_CAMERAS, GenerationOptions, ShardJob, ShardSummary
from failgen_core.generation.plan import (
           check_options,
           clean_temporaries,
           load_task,
           plan_shards,
           prepare_root,
           select,
)
from failgen_core.generation.run import RunSummary, run_generation
from failgen_core.generation.shard import generate_shard, shard_done

__all__ = ["DEFAULT_CAMERAS", "GenerationOptions", "RunSummary", "ShardJob", "ShardSummary", "check_options",
           "clean_temporaries", "generate_shard", "load_task", "plan_shards", "prepare_root", "run_generation",
           "select", "shard_done"]
