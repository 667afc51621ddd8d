"""What a generation run is asked for, and its unit of work: a (task, seed) shard job."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from failgen_core.failures.types import FAILURE_TYPES

DEFAULT_CAMERAS = ("front", "overhead", "wrist")


@dataclass(frozen=True)
class GenerationOptions:
    """What to generate and how (everything that changes the output is part of the shard id)."""

    root: Path  # dataset folder
    tasks: tuple[str, ...]  # task names or YAML paths
    seeds: int = 3  # seeds 0..seeds-1
    types: tuple[str, ...] = FAILURE_TYPES  # failure types to inject
    cameras: tuple[str, ...] = DEFAULT_CAMERAS  # grid rows, top to bottom
    image_size: int = 256  # pixels (square)
    templates: str | None = None  # answer template YAML; None = packaged default
    failures_dir: str | None = None  # directory of failure configs; None = packaged library
    renderer: str = "tiny"  # "tiny" (CPU) or "egl"; resolve "auto" with sim.camera.resolve_renderer first
    robot_visual: str = "light"  # Panda meshes in images: "light" (fast) or "detailed" (see sim.world.panda_urdf)
    workers: int = 1
    # Also write every sub-task grid as a file (grids/<task>/<episode>/<k>.png), as before composed
    # grids; off, a grid is composed from the episode's frames when it is needed (same bytes).
    store_grids: bool = False
    shard_index: int = 0
    num_shards: int = 1


@dataclass(frozen=True)
class ShardJob:
    """One unit of work: (task, seed) with its options."""

    shard_id: str
    task: str  # task name
    seed: int
    options: GenerationOptions
    task_ref: str = ""  # what the user named: a library name or a YAML path


@dataclass
class ShardSummary:
    """What a shard did (also the shard.json manifest)."""

    shard_id: str
    task: str
    seed: int
    planned: int = 0
    kept: int = 0
    discarded: int = 0
    errored: int = 0
    kept_by_type: dict[str, int] = field(default_factory=dict)
    discarded_by: dict[str, int] = field(default_factory=dict)  # "type:keyframe:reason" -> count
    # Reasons: not_broken (the task still succeeded), nominal_failed, and the physical-meaning checks of
    # failgen_core.outcomes.invalid_reason (slip_not_fired, wrong_object_held, unexplained_motion, ...).
    failed_differs: int = 0  # kept failures whose measured failed sub-task is not the injected keyframe
    nominal_rule_failures: int = 0  # nominal episodes (kept: their predicate holds) with a failing outcome rule
    seconds: float = 0.0
    sim_seconds: float = 0.0
    render_seconds: float = 0.0
    skipped: bool = False  # already complete on disk
