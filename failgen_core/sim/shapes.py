"""Free-object shapes beyond primitives: meshes generated at run time (mug, ring, L-shape).

Each shape is built in code from its size values: a triangle mesh for drawing (pybullet's visual
shape, the scene record, the replay and the explorers) and a compound of convex primitives for
collision, so that the shape has real contacts (a ring is a circle of short boxes, a mug a
cylinder with a handle, an L two boxes). The base frame of a body is the frame the task's
keyframes address as ``center``: the mug's axis at half its height, the ring's centre, the middle
of the L's long arm (where the hand grasps it). The mass centres on the base frame (pybullet
reports a body's pose as that of its inertial frame, which must stay the frame keyframes address).

No pybullet import here: :mod:`failgen_core.sim.world` creates the shapes, and loaders of task
files validate sizes without a simulator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

# shape -> (number of size values, what they mean)
MESH_SHAPES: dict[str, tuple[int, str]] = {
    "mug": (2, "radius height"),
    "ring": (2, "ring radius (centre of the tube), tube radius"),
    "lshape": (4, "long arm length, short arm length, arm width, height"),
}
MUG_WALL_M = 0.004
MUG_HANDLE_M = 0.018  # how far the handle stands off the wall
RING_SEGMENTS = 12


@dataclass(frozen=True)
class CollisionBox:
    """A box of a shape's collision compound: half extents, centre and yaw in the base frame."""

    half: tuple[float, float, float]
    pos: tuple[float, float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class CollisionCylinder:
    """An upright cylinder of a shape's collision compound, centred at ``pos`` in the base frame."""

    radius: float
    length: float
    pos: tuple[float, float, float]


@dataclass(frozen=True)
class MeshShape:
    """A generated shape: visual mesh, collision parts and the extents the scene code needs."""

    kind: str
    vertices: np.ndarray  # (n, 3) float, base frame (m)
    faces: np.ndarray  # (m, 3) int, counter-clockwise seen from outside
    normals: np.ndarray  # (n, 3) per-vertex unit normals
    parts: tuple[CollisionBox | CollisionCylinder, ...]
    half_extents: tuple[float, float, float]  # axis-aligned half size about the base frame
    footprint_m: float  # radius of the disc on the table the body may occupy (placement spacing)
    yaw_symmetry_rad: float  # 2 pi: any yaw grasps alike; 0: none


def _check(kind: str, size: tuple[float, ...]) -> None:
    if kind not in MESH_SHAPES:
        raise ValueError(f"unknown mesh shape {kind!r}; known: {', '.join(MESH_SHAPES)}")
    need, words = MESH_SHAPES[kind]
    if len(size) != need:
        raise ValueError(f"a {kind} needs {need} size values ({words}), got {len(size)}")
    if any(s <= 0 for s in size):
        raise ValueError("sizes must be positive")


def _grid_faces(rows: int, cols: int, offset: int, *, wrap_cols: bool = True, flip: bool = False) -> list[list[int]]:
    """Quads (as two triangles) of a rows x cols vertex grid stored row-major from ``offset``."""
    faces = []
    last = cols if wrap_cols else cols - 1
    for i in range(rows - 1):
        for j in range(last):
            a = offset + i * cols + j
            b = offset + i * cols + (j + 1) % cols
            c = offset + (i + 1) * cols + (j + 1) % cols
            d = offset + (i + 1) * cols + j
            tris = [[a, b, c], [a, c, d]]
            faces.extend([[t[0], t[2], t[1]] for t in tris] if flip else tris)
    return faces


class _Builder:
    """Collects mesh parts; smooth parts share vertices, flat parts get a vertex per face corner."""

    def __init__(self) -> None:
        self.vertices: list[np.ndarray] = []
        self.faces: list[np.ndarray] = []
        self.normals: list[np.ndarray] = []
        self.count = 0

    def add(self, verts: np.ndarray, faces: list[list[int]], *, smooth: bool) -> None:
        verts = np.asarray(verts, dtype=float)
        tri = np.asarray(faces, dtype=np.int64)
        if not smooth:
            verts = verts[tri.reshape(-1)]
            tri = np.arange(len(verts)).reshape(-1, 3)
        normals = np.zeros_like(verts)
        cross = np.cross(verts[tri[:, 1]] - verts[tri[:, 0]], verts[tri[:, 2]] - verts[tri[:, 0]])
        for corner in range(3):
            np.add.at(normals, tri[:, corner], cross)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.where(length > 1e-12, normals / np.maximum(length, 1e-12), np.array([0.0, 0.0, 1.0]))
        self.vertices.append(verts)
        self.faces.append(tri + self.count)
        self.normals.append(normals)
        self.count += len(verts)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (np.concatenate(self.vertices), np.concatenate(self.faces), np.concatenate(self.normals))


def _tube(radius: float, z0: float, z1: float, n: int, *, inward: bool = False) -> tuple[np.ndarray, list[list[int]]]:
    """An open cylinder wall (axis z) from z0 to z1."""
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    verts = np.concatenate([np.column_stack([ring, np.full(n, z0)]), np.column_stack([ring, np.full(n, z1)])])
    return verts, _grid_faces(2, n, 0, flip=inward)


def _annulus(r_in: float, r_out: float, z: float, n: int, *, down: bool = False) -> tuple[np.ndarray, list[list[int]]]:
    """A flat ring (a disc when ``r_in`` is 0) at height z, facing up (or down)."""
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    verts = np.concatenate([np.column_stack([r * np.cos(a), r * np.sin(a), np.full(n, z)]) for r in (r_out, r_in)])
    return verts, _grid_faces(2, n, 0, flip=down)


def _torus(major: float, minor: float, n_major: int, n_minor: int, *, arc: float = 2 * math.pi,
           axis: str = "z") -> tuple[np.ndarray, list[list[int]]]:
    """A torus (or an arc of one) around the z axis; ``axis='y'`` stands it in the x-z plane."""
    closed = arc >= 2 * math.pi - 1e-9
    u = np.linspace(0, arc, n_major, endpoint=not closed)
    v = np.linspace(0, 2 * math.pi, n_minor, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    x = (major + minor * np.cos(vv)) * np.cos(uu)
    y = (major + minor * np.cos(vv)) * np.sin(uu)
    z = minor * np.sin(vv)
    verts = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    faces = _grid_faces(n_major, n_minor, 0)
    if closed:  # join the last ring of the tube to the first
        last = (n_major - 1) * n_minor
        for j in range(n_minor):
            a, b = last + j, last + (j + 1) % n_minor
            c, d = (j + 1) % n_minor, j
            faces.extend([[a, b, c], [a, c, d]])
    if axis == "y":
        verts = verts[:, [0, 2, 1]] * np.array([1.0, -1.0, 1.0])
    return verts, faces


def _prism(polygon: list[tuple[float, float]], z0: float, z1: float) -> tuple[np.ndarray, list[list[int]]]:
    """A vertical extrusion of a simple counter-clockwise polygon (fan-triangulated caps: convex pieces only)."""
    n = len(polygon)
    p = np.array(polygon, dtype=float)
    verts = np.concatenate([np.column_stack([p, np.full(n, z0)]), np.column_stack([p, np.full(n, z1)])])
    faces = _grid_faces(2, n, 0)
    for k in range(1, n - 1):
        faces.append([0, k + 1, k])  # bottom faces down
        faces.append([n, n + k, n + k + 1])  # top faces up
    return verts, faces


def _mug(radius: float, height: float) -> MeshShape:
    n = 32
    h2 = height / 2
    wall, floor = MUG_WALL_M, 0.006
    b = _Builder()
    b.add(*_tube(radius, -h2, h2, n), smooth=True)
    b.add(*_tube(radius - wall, -h2 + floor, h2, n, inward=True), smooth=True)
    b.add(*_annulus(radius - wall, radius, h2, n), smooth=False)  # rim
    b.add(*_annulus(0.0, radius, -h2, n, down=True), smooth=False)  # bottom
    b.add(*_annulus(0.0, radius - wall, -h2 + floor, n), smooth=False)  # inside floor
    # The handle: half a torus in the x-z plane, standing off the wall at +x.
    loop = height * 0.28
    tube = 0.0055
    verts, faces = _torus(loop, tube, 14, 10, arc=math.pi, axis="y")
    verts = verts @ np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]).T  # arc opens towards -x
    verts += np.array([radius - 0.002, 0.0, 0.0])
    b.add(verts, faces, smooth=True)
    v, f, nrm = b.arrays()
    hx = radius + loop + tube
    handle = CollisionBox((loop / 2 + tube / 2, tube, loop + tube), (radius + loop / 2, 0.0, 0.0))
    return MeshShape("mug", v, f, nrm, (CollisionCylinder(radius, height, (0.0, 0.0, 0.0)), handle),
                     ((hx + radius) / 2, radius, h2), max(hx, radius) * 1.05, 0.0)


def _ring(major: float, minor: float) -> MeshShape:
    b = _Builder()
    b.add(*_torus(major, minor, 40, 14), smooth=True)
    v, f, nrm = b.arrays()
    seg = 2 * math.pi * major / RING_SEGMENTS
    parts = tuple(
        CollisionBox((seg / 2 * 1.04, minor * 0.92, minor), (major * math.cos(a), major * math.sin(a), 0.0),
                     a + math.pi / 2)
        for a in (2 * math.pi * i / RING_SEGMENTS for i in range(RING_SEGMENTS)))
    outer = major + minor
    return MeshShape("ring", v, f, nrm, parts, (outer, outer, minor), outer * 1.05, 2 * math.pi)


def _lshape(long_m: float, short_m: float, width: float, height: float) -> MeshShape:
    """An L lying flat: the long arm along x centred on the origin, the short arm along +y at its +x end."""
    h2, l2, w2 = height / 2, long_m / 2, width / 2
    b = _Builder()
    b.add(*_prism([(-l2, -w2), (l2, -w2), (l2, w2), (-l2, w2)], -h2, h2), smooth=False)
    b.add(*_prism([(l2 - width, w2), (l2, w2), (l2, short_m - w2), (l2 - width, short_m - w2)], -h2, h2),
          smooth=False)
    v, f, nrm = b.arrays()
    arm = short_m - width
    long_box = CollisionBox((l2, w2, h2), (0.0, 0.0, 0.0))
    short_box = CollisionBox((w2, arm / 2, h2), (l2 - w2, w2 + arm / 2, 0.0))
    half = (l2, max(w2, short_m - w2), h2)
    return MeshShape("lshape", v, f, nrm, (long_box, short_box), half,
                     math.hypot(l2, short_m - w2) * 1.05, 0.0)


@lru_cache(maxsize=64)
def mesh_shape(kind: str, size: tuple[float, ...]) -> MeshShape:
    """The generated shape of ``kind`` with ``size`` values (cached; treat the arrays as read-only).

    Raises:
        ValueError: an unknown kind or the wrong number of sizes.
    """
    size = tuple(float(s) for s in size)
    _check(kind, size)
    if kind == "mug":
        return _mug(*size)
    if kind == "ring":
        return _ring(*size)
    return _lshape(*size)


def rest_extent(kind: str, size: tuple[float, ...] | list[float]) -> tuple[float, float]:
    """(half height as it rests, footprint radius) of any free shape, primitive or mesh."""
    if kind == "box":
        return size[2] / 2, max(size[0], size[1]) * 0.6
    if kind == "cylinder":
        return size[1] / 2, size[0]
    if kind == "sphere":
        return size[0], size[0]
    shape = mesh_shape(kind, tuple(size))
    return shape.half_extents[2], shape.footprint_m


def grasp_radius(kind: str, size: tuple[float, ...] | list[float]) -> float:
    """How far from the base frame's vertical axis the hand grasps a shape: a ring's rim, else 0 (m)."""
    return float(size[0]) if kind == "ring" else 0.0


def half_extents(kind: str, size: tuple[float, ...] | list[float]) -> tuple[float, float, float]:
    """Axis-aligned half size about the base frame of any free shape (m)."""
    if kind == "box":
        return (size[0] / 2, size[1] / 2, size[2] / 2)
    if kind == "cylinder":
        return (size[0], size[0], size[1] / 2)
    if kind == "sphere":
        return (size[0],) * 3
    return mesh_shape(kind, tuple(size)).half_extents




def record_mesh(kind: str, size: tuple[float, ...] | list[float]) -> tuple[list[list[float]], list[list[int]]]:
    """The shape's mesh for a scene record: vertices welded (0.1 mm grid) and faces, as JSON lists."""
    mesh = mesh_shape(kind, tuple(size))
    rounded = np.round(mesh.vertices, 4)
    unique, inverse = np.unique(rounded, axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[mesh.faces]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return unique.tolist(), faces[keep].tolist()


__all__ = ["MESH_SHAPES", "CollisionBox", "CollisionCylinder", "MeshShape", "grasp_radius", "half_extents", "mesh_shape",
           "record_mesh", "rest_extent"]
