"""What each worker process builds once and reuses: the simulated world, the renderer, the templates."""

from __future__ import annotations

from typing import Any

_STATE: dict[str, Any] = {}


def world_for(robot_visual: str = "light") -> Any:
    key = ("world", robot_visual)
    if key not in _STATE:
        from failgen_core.sim.world import World

        _STATE[key] = World(robot_visual=robot_visual)
    return _STATE[key]


def renderer_for(size: int, kind: str) -> Any:
    key = ("renderer", size, kind)
    if key not in _STATE:
        from failgen_core.sim.camera import Renderer

        _STATE[key] = Renderer(size=size, renderer=kind)
    return _STATE[key]


def templates_for(path: str | None) -> Any:
    key = ("templates", path)
    if key not in _STATE:
        from failgen_core.qa import load_templates

        _STATE[key] = load_templates(path)
    return _STATE[key]

