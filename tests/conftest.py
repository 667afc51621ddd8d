"""Shared fixtures: one pybullet world per test session, reset before each test that asks for it."""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from failgen_core.sim.world import World


@pytest.fixture(scope="session")
def sim_world() -> Iterator[World]:
    """A pybullet DIRECT world for the whole session (pybullet is imported only when asked for)."""
    from failgen_core.sim.world import World

    world = World()
    yield world
    world.close()


@pytest.fixture
def world(sim_world: World) -> World:
    """The session world, reset to an empty table with the Panda at rest."""
    sim_world.reset()
    return sim_world
