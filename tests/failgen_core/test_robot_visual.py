"""The light Panda visuals change images only: the physics is bit-identical to the detailed URDF."""

from __future__ import annotations

import numpy as np
import pytest

from failgen_core.episode import run_episode
from failgen_core.sim.camera import Renderer
from failgen_core.sim.world import World, panda_urdf
from failgen_core.tasks.library import get_task


def test_light_urdf_draws_arm_links_with_collision_meshes_and_keeps_the_hand() -> None:
    text = open(panda_urdf("light")).read()
    assert "meshes/visual/link" not in text and "meshes/collision/link3.obj" in text
    assert "meshes/visual/hand.obj" in text and "meshes/visual/finger.obj" in text
    with pytest.raises(ValueError, match="robot_visual"):
        panda_urdf("fancy")


def test_same_trajectory_with_light_and_detailed_visuals() -> None:
    task = get_task("push_button")
    light, detailed = World(robot_visual="light"), World(robot_visual="detailed")
    try:
        a, b = run_episode(light, task, 2), run_episode(detailed, task, 2)
        for key in a.steps:
            assert np.array_equal(a.steps[key], b.steps[key]), key
        assert np.array_equal(a.objects["pos"], b.objects["pos"])
        img_a, _ = Renderer(size=64).render(light, "front")
        img_b, _ = Renderer(size=64).render(detailed, "front")
        assert img_a.shape == img_b.shape == (64, 64, 3)
        a.release()
        b.release()
    finally:
        light.close()
        detailed.close()


def test_auto_renderer_resolution(monkeypatch: pytest.MonkeyPatch) -> None:
    from failgen_core.sim.camera import resolve_renderer

    assert resolve_renderer("tiny") == "tiny" and resolve_renderer("egl") == "egl"
    monkeypatch.setenv("FAILATLAS_RENDERER", "egl")
    assert resolve_renderer("auto") == "egl"
    monkeypatch.setenv("FAILATLAS_RENDERER", "tiny")
    assert resolve_renderer("auto") == "tiny"
    monkeypatch.delenv("FAILATLAS_RENDERER")
    from pathlib import Path

    if not Path("/dev/nvidia0").exists():
        assert resolve_renderer("auto") == "tiny"  # no GPU: CPU TinyRenderer
    with pytest.raises(ValueError, match="renderer"):
        resolve_renderer("opengl")
