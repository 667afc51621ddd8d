"""Typed records of the dataset folder and the Parquet schemas derived from them.

This module is the contract between generation and everything that reads a dataset folder.
Each record is a frozen dataclass; the Arrow schema of its Parquet file is
derived from the dataclass fields in one place (:func:`arrow_schema`), so the two cannot drift.

Conventions:
    * Ids are strings: hex for generated data (see :mod:`failgen_core.dataset.ids`), the source's own when imported.
    * ``failure_type`` / ``failure_mode`` are ``"none"`` for a nominal episode.
    * ``failure_keyframe`` and ``failed_subtask`` are ``None`` for a nominal episode.
    * JSON-valued fields (``params``, ``failure_spec``, ``scene``) are JSON text.
    * Paths (``grid_path``, image paths) are relative to the dataset root, POSIX separators.
    * ``grid_sha256`` is :func:`image_checksum` of the grid file, recorded by its writer.
"""

from __future__ import annotations

import dataclasses
import hashlib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import pyarrow as pa

GENERATOR_VERSION = "0.2.0"  # 0.2: per-step held body, contacts, poses; measured outcomes

# Marker types for columns whose Arrow type is not implied by the Python annotation.
Float32 = Annotated[float, "float32"]
Vec3 = Annotated[tuple[float, float, float], "vec3"]
Quat = Annotated[tuple[float, float, float, float], "quat"]
Joints9 = Annotated[tuple[float, ...], "joints9"]
Int16 = Annotated[int, "int16"]


@dataclass(frozen=True)
class EpisodeRecord:
    """One rollout of (task, seed, failure spec or none): a row of ``episodes.parquet``."""

    episode_id: str  # hash of (task, seed, failure spec, generator version)
    task: str  # task name (file stem in tasks/)
    seed: int  # scene randomisation seed
    failure_type: str  # one of the 11 failure types, or "none" for the nominal episode
    failure_mode: str  # one of the 7 AHA modes, or "none"
    failure_keyframe: int | None  # keyframe index where the failure was injected
    failed_subtask: int | None  # first sub-task that counts as failed (label "no" from here on)
    failure_spec: str  # JSON: the planned spec (type, keyframe, config parameters)
    params: str  # JSON: the sampled parameters (axis, delta, fail_after, pair, alternative, ...)
    source_episode_id: str | None  # nominal episode of the same (task, seed); None for nominal
    success: bool  # task success predicate after rollout plus settling
    num_keyframes: int  # K
    num_steps: int  # simulation steps recorded
    scene: str  # JSON: sampled object placements, colours, sizes
    shard_id: str  # shard that produced this row
    generator_version: str  # failgen_core version
    sim_seconds: float  # wall-clock seconds spent simulating (without rendering)
    render_seconds: float  # wall-clock seconds spent rendering frames and grids
    slip_step: int | None = None  # simulation step at which an injected release let go of the held object; None otherwise
    outcome: str = "{}"  # JSON: the measured outcome of every sub-task (failgen_core.outcomes.EpisodeOutcome)


@dataclass(frozen=True)
class KeyframeRecord:
    """One keyframe of one episode: a row of ``keyframes.parquet``."""

    episode_id: str
    k: int  # keyframe index 0..K-1 (in executed order)
    source_k: int  # index of this keyframe in the task file (differs after a swap of keyframes)
    anchor: str  # object / fixture link / "world" the pose is relative to
    nominal_pos: Vec3  # world target position of the unperturbed keyframe (m)
    nominal_quat: Quat  # world target orientation of the unperturbed keyframe (x, y, z, w)
    target_pos: Vec3  # world target actually commanded (after perturbation)
    target_quat: Quat
    reached_pos: Vec3  # end-effector position when the motion to this keyframe ended
    reached_quat: Quat
    gripper_action: str  # "open", "close" or "none" (as executed)
    perturbed: bool  # True when a failure changed this keyframe
    step_index: int  # first simulation step of this keyframe
    end_step: int  # last simulation step of this keyframe (inclusive)
    expected_pos: Vec3 = (0.0, 0.0, 0.0)  # world target of the task file's keyframe k now (what sub-task k asks for)
    expected_quat: Quat = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class StepRecord:
    """One simulation step of one episode: a row of ``steps.parquet``."""

    episode_id: str
    step: int
    t: Float32  # seconds since episode start
    q: Joints9  # 7 arm joints + 2 finger joints (rad, m)
    ee_pos: Vec3
    ee_quat: Quat
    gripper_command: Float32  # commanded finger opening (m per finger); 0 = closed
    active_keyframe: Int16  # keyframe being executed; -1 while settling
    held: str | None = None  # body the gripper holds (attached) after this step; None when nothing
    finger_contacts: str = ""  # comma-separated bodies touching a finger ("table" for the table)
    arm_contacts: str = ""  # comma-separated bodies touching any other robot link
    held_contacts: str = ""  # comma-separated bodies (not the robot) touching the held body: its support


@dataclass(frozen=True)
class ObjectPoseRecord:
    """Pose of one object (or fixture base) at one step: a row of ``objects.parquet``."""

    episode_id: str
    object: str
    step: int
    pos: Vec3
    quat: Quat
    joint: Float32  # fixture joint position (drawer/lid/button), NaN for free objects


@dataclass(frozen=True)
class QARecord:
    """One question-answer pair (one per sub-task of an episode): a row of ``qa.parquet``."""

    qa_id: str  # hash of (episode_id, subtask)
    episode_id: str
    task: str
    seed: int
    subtask: int  # sub-task index k
    question: str
    label: str  # "yes" or "no"
    explanation: str  # full answer text, e.g. "No, the gripper ..." or "Yes, ..." (label word, then a comma)
    terse_explanation: str  # the terse template variant of the same answer
    failure_type: str  # the episode's failure type ("none" for nominal)
    failure_mode: str
    grid_path: str  # relative to the dataset root
    camera_order: str  # comma-separated rows of the grid, top to bottom
    shard_id: str
    grid_sha256: str | None = None  # image_checksum of the grid file as written; None: not recorded (older shards)


@dataclass(frozen=True)
class ErrorRecord:
    """An item that could not be used (a generation item that raised, a bad import item): a line of
    ``errors.jsonl``."""

    spec: dict[str, Any] | None  # what the item was (a failure variant's key; an import item's index and id)
    exception: str
    traceback_tail: str
    extra: dict[str, Any] = field(default_factory=dict)


def image_checksum(data: bytes) -> str:
    """The checksum recorded for an image file (``QARecord.grid_sha256``): sha256 of its bytes, hex.

    Readers compare it with the file's bytes before they ship or show the image, without decoding:
    a file damaged or replaced after it was written no longer matches.
    """
    return hashlib.sha256(data).hexdigest()


def file_checksum(path: str | Path) -> str:
    """:func:`image_checksum` of a file's bytes."""
    return image_checksum(Path(path).read_bytes())


FILE_RECORDS: dict[str, type] = {
    "episodes.parquet": EpisodeRecord,
    "keyframes.parquet": KeyframeRecord,
    "steps.parquet": StepRecord,
    "objects.parquet": ObjectPoseRecord,
    "qa.parquet": QARecord,
}

_MARKER_TYPES = {
    "float32": pa.float32(),
    "vec3": pa.list_(pa.float32(), 3),
    "quat": pa.list_(pa.float32(), 4),
    "joints9": pa.list_(pa.float32(), 9),
    "int16": pa.int16(),
}


def _arrow_type(annotation: Any) -> tuple[pa.DataType, bool]:
    """Map a resolved annotation to (Arrow type, nullable)."""
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        base, marker = typing.get_args(annotation)[:2]
        return _MARKER_TYPES[marker], False
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        arrow, _ = _arrow_type(args[0])
        return arrow, True
    simple = {str: pa.string(), int: pa.int64(), float: pa.float64(), bool: pa.bool_()}
    if annotation in simple:
        return simple[annotation], False
    raise TypeError(f"no Arrow type for annotation {annotation!r}")


def arrow_schema(record_type: type) -> pa.Schema:
    """The Arrow schema of a record dataclass (field order and nullability preserved)."""
    hints = typing.get_type_hints(record_type, include_extras=True)
    fields = []
    for f in dataclasses.fields(record_type):
        arrow, nullable = _arrow_type(hints[f.name])
        fields.append(pa.field(f.name, arrow, nullable=nullable))
    return pa.schema(fields)


def to_table(record_type: type, rows: list[Any]) -> pa.Table:
    """Build an Arrow table of ``record_type`` rows (dataclass instances) with its schema."""
    schema = arrow_schema(record_type)
    columns = {name: [getattr(r, name) for r in rows] for name in schema.names}
    return pa.table(columns, schema=schema)


def columns_table(record_type: type, columns: dict[str, Any]) -> pa.Table:
    """Build an Arrow table from column arrays (fast path for steps and object poses).

    A column left out is filled with its field's default, when it has one.
    """
    schema = arrow_schema(record_type)
    defaults = {f.name: f.default for f in dataclasses.fields(record_type) if f.default is not dataclasses.MISSING}
    missing = set(schema.names) - set(columns) - set(defaults)
    if missing:
        raise ValueError(f"{record_type.__name__}: missing columns {sorted(missing)}")
    n = len(next(iter(columns.values()))) if columns else 0
    return pa.table({name: columns[name] if name in columns else pa.array([defaults[name]] * n, schema.field(name).type)
                     for name in schema.names}, schema=schema)


def parquet_write_options(record_type: type) -> dict[str, Any]:
    """Writer options per file: float columns of steps/objects use byte_stream_split, no dictionary."""
    if record_type in (StepRecord, ObjectPoseRecord):
        schema = arrow_schema(record_type)
        float_paths: list[str] = []
        float_names: set[str] = set()
        for f in schema:
            if pa.types.is_floating(f.type):
                float_paths.append(f.name)
                float_names.add(f.name)
            elif pa.types.is_fixed_size_list(f.type) and pa.types.is_floating(f.type.value_type):
                float_paths.append(f"{f.name}.list.element")
                float_names.add(f.name)
        return {
            "use_dictionary": [n for n in schema.names if n not in float_names and n != "step"],
            "use_byte_stream_split": float_paths,
            "compression": "zstd",
        }
    return {"compression": "zstd"}
