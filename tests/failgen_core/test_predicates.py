"""Tests of the registered success predicates on small real pybullet scenes, and of their validation.

Each predicate gets a scene where it must hold and one where it must not. Scenes are built with
``World.add_primitive`` / ``World.add_fixture``; objects are dropped and settled by the physics,
or teleported (and judged without stepping) where a pose must be exact.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from failgen_core.sim.world import Body, World
from failgen_core.tasks.predicates import (
    PREDICATES,
    PredicateContext,
    bodies_in,
    evaluate,
    validate_predicate,
)

BLOCK_M = 0.04


def block(world: World, name: str, xyz: tuple[float, float, float], *, size_m: float = BLOCK_M,
          rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Body:
    """A cube of side ``size_m`` with its centre at ``xyz`` (optionally tilted)."""
    body = world.add_primitive(name, shape="box", size=(size_m, size_m, size_m), position=xyz, yaw=rpy[2],
                               color=(0.8, 0.2, 0.2, 1.0), mass_kg=0.1, friction=1.0, description=name)
    if rpy[0] or rpy[1]:
        teleport(world, name, xyz, rpy)
    return body


def cylinder(world: World, name: str, xyz: tuple[float, float, float], *, radius_m: float = 0.025,
             height_m: float = 0.05) -> Body:
    """An upright cylinder with its centre at ``xyz``."""
    return world.add_primitive(name, shape="cylinder", size=(radius_m, height_m), position=xyz, yaw=0.0,
                               color=(0.2, 0.6, 0.2, 1.0), mass_kg=0.1, friction=1.0, description=name)


def fixture(world: World, name: str, kind: str, xy: tuple[float, float], *, joint: float = 0.0) -> Body:
    """A fixture of ``kind`` standing on the table at ``xy``, yaw 0."""
    return world.add_fixture(name, kind=kind, position=(xy[0], xy[1], 0.0), yaw=0.0, color=(0.5, 0.5, 0.5, 1.0),
                             description=name, initial_joint=joint)


def teleport(world: World, name: str, xyz: tuple[float, float, float] | np.ndarray,
             rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
    """Put a body's base at ``xyz`` with orientation ``rpy``, at rest."""
    c = world.client
    c.resetBasePositionAndOrientation(world.bodies[name].uid, list(xyz), c.getQuaternionFromEuler(rpy))
    c.resetBaseVelocity(world.bodies[name].uid, (0, 0, 0), (0, 0, 0))


def settle(world: World, steps: int = 90) -> None:
    """Let the physics run for ``steps`` ticks."""
    for _ in range(steps):
        world.step()


def context(world: World, *, initial: dict[str, np.ndarray] | None = None,
            presses: dict[str, int] | None = None) -> PredicateContext:
    """A predicate context of the world now (initial positions = now unless given)."""
    if initial is None:
        initial = {n: world.body_pose(n)[0] for n in world.bodies}
    return PredicateContext(world, initial, dict(presses or {}))


def holds(expr: dict[str, Any], ctx: PredicateContext) -> bool:
    """Validate ``expr`` against the world's bodies, then evaluate it."""
    validate_predicate(expr, {n: b.kind for n, b in ctx.world.bodies.items()}, key="success")
    return evaluate(expr, ctx)


def test_registry_has_the_documented_predicates() -> None:
    expected = {"lifted", "on_top", "inside", "joint_above", "joint_below", "pressed", "pressed_in_order",
                "upright", "near", "on_table"}
    assert expected <= set(PREDICATES)


# ----------------------------------------------------------------------------- lifted / on_table
def test_lifted_true_above_threshold_false_below(world: World) -> None:
    block(world, "cube", (0.5, 0.0, 0.021))
    settle(world)
    initial = {"cube": world.body_pose("cube")[0]}
    start = initial["cube"]
    teleport(world, "cube", start + np.array([0.0, 0.0, 0.12]))
    assert holds({"lifted": {"object": "cube", "height_m": 0.1}}, context(world, initial=initial))
    assert not holds({"lifted": {"object": "cube", "height_m": 0.15}}, context(world, initial=initial))
    teleport(world, "cube", start + np.array([0.0, 0.0, 0.03]))
    assert not holds({"lifted": {"object": "cube"}}, context(world, initial=initial))  # default 8 cm
    # Sideways motion is not lifting.
    teleport(world, "cube", start + np.array([0.2, 0.0, 0.0]))
    assert not holds({"lifted": {"object": "cube", "height_m": 0.01}}, context(world, initial=initial))


def test_on_table_resting_true_raised_stacked_or_held_false(world: World) -> None:
    block(world, "a", (0.5, 0.0, 0.021))
    block(world, "b", (0.5, 0.0, 0.063))
    settle(world)
    ctx = context(world)
    assert holds({"on_table": {"object": "a"}}, ctx)
    assert not holds({"on_table": {"object": "b"}}, ctx)  # stacked on a
    teleport(world, "a", (0.5, 0.2, 0.07))
    assert not holds({"on_table": {"object": "a"}}, context(world))
    teleport(world, "a", (0.5, 0.2, BLOCK_M / 2))
    assert holds({"on_table": {"object": "a"}}, context(world))
    world.attach("a")
    assert not holds({"on_table": {"object": "a"}}, context(world))


# ----------------------------------------------------------------------------- on_top
def test_on_top_of_block(world: World) -> None:
    block(world, "base", (0.5, 0.0, 0.021))
    block(world, "top", (0.5, 0.0, 0.065))
    block(world, "side", (0.5, 0.15, 0.021))
    settle(world)
    ctx = context(world)
    assert holds({"on_top": {"object": "top", "support": "base"}}, ctx)
    assert not holds({"on_top": {"object": "side", "support": "base"}}, ctx)  # beside, on the table
    assert not holds({"on_top": {"object": "base", "support": "top"}}, ctx)  # under, not on
    # Hovering 5 cm above the support's top face is not resting on it.
    base_pos = world.body_pose("base")[0]
    teleport(world, "side", base_pos + np.array([0.0, 0.0, BLOCK_M + 0.05]))
    assert not holds({"on_top": {"object": "side", "support": "base"}}, context(world))
    # Resting on top but held by the hand does not count.
    world.attach("top")
    assert not holds({"on_top": {"object": "top", "support": "base"}}, context(world))


def test_on_top_of_a_toppled_support(world: World) -> None:
    # A 6 x 6 x 3 cm slab knocked onto its side is 6 cm tall; a block resting on it is on top of it,
    # although its height above the slab's centre is along the slab's own y axis, not its z axis.
    world.add_primitive("slab", shape="box", size=(0.06, 0.06, 0.03), position=(0.5, 0.0, 0.03), yaw=0.0,
                        color=(0.2, 0.2, 0.8, 1.0), mass_kg=0.3, friction=1.0, description="slab")
    teleport(world, "slab", (0.5, 0.0, 0.03), (math.pi / 2, 0.0, 0.0))
    block(world, "top", (0.5, 0.0, 0.06 + BLOCK_M / 2 + 0.002))
    settle(world)
    ctx = context(world)
    assert holds({"on_top": {"object": "top", "support": "slab"}}, ctx)
    # The toppled slab itself rests on the table with its new vertical extent.
    assert holds({"on_table": {"object": "slab"}}, ctx)


def test_on_top_of_plate(world: World) -> None:
    plate = fixture(world, "plate", "plate", (0.5, 0.15))
    top_z = plate.points["top_z"]
    cylinder(world, "can", (0.5, 0.15, top_z + 0.028))
    cylinder(world, "other", (0.5, -0.1, 0.026))
    settle(world)
    ctx = context(world)
    assert holds({"on_top": {"object": "can", "support": "plate"}}, ctx)
    assert not holds({"on_top": {"object": "other", "support": "plate"}}, ctx)
    # At plate height but outside its radius.
    outside = 0.5 + plate.points["radius"] + 0.02
    teleport(world, "other", (outside, 0.15, top_z + 0.025))
    assert not holds({"on_top": {"object": "other", "support": "plate"}}, context(world))


def test_on_top_of_a_fixture_without_top_face_is_an_error(world: World) -> None:
    fixture(world, "tray", "tray", (0.5, 0.15))
    block(world, "cube", (0.5, -0.1, 0.021))
    with pytest.raises(ValueError, match="no top face"):
        evaluate({"on_top": {"object": "cube", "support": "tray"}}, context(world))


# ----------------------------------------------------------------------------- inside
def test_inside_tray(world: World) -> None:
    tray = fixture(world, "tray", "tray", (0.5, 0.15))
    block(world, "in", (0.5, 0.15, tray.points["floor_z"] + BLOCK_M / 2 + 0.004))
    block(world, "out", (0.5, -0.1, 0.021))
    settle(world)
    ctx = context(world)
    assert holds({"inside": {"object": "in", "container": "tray"}}, ctx)
    assert not holds({"inside": {"object": "out", "container": "tray"}}, ctx)
    teleport(world, "out", (0.5, 0.15, 0.25))  # above the tray, not in it
    assert not holds({"inside": {"object": "out", "container": "tray"}}, context(world))
    world.attach("in")
    assert not holds({"inside": {"object": "in", "container": "tray"}}, context(world))


def test_inside_lidbox(world: World) -> None:
    box = fixture(world, "box", "lidbox", (0.5, 0.1), joint=1.6)  # lid open
    block(world, "in", (0.5, 0.1, 0.008 + BLOCK_M / 2 + 0.004))
    block(world, "out", (0.5, -0.15, 0.021))
    settle(world)
    assert world.joint_position("box") > 1.4  # the lid stayed open while the block fell in
    ctx = context(world)
    assert holds({"inside": {"object": "in", "container": "box"}}, ctx)
    assert not holds({"inside": {"object": "out", "container": "box"}}, ctx)
    teleport(world, "out", (0.5, 0.1, box.points["hinge_z"] + 0.1))
    assert not holds({"inside": {"object": "out", "container": "box"}}, context(world))


def test_inside_drawer_follows_the_drawer_link(world: World) -> None:
    opened_m = 0.15
    drawer = fixture(world, "drawer", "drawer", (0.7, 0.0), joint=opened_m)
    floor_z = drawer.points["floor_z"]
    # In the pulled-out drawer (the drawer link moves along -x by the joint position).
    block(world, "in", (0.7 - opened_m, 0.0, floor_z + BLOCK_M / 2 + 0.004))
    # Behind the pulled-out drawer, in the cabinet: inside the cabinet's frame, not the drawer's.
    block(world, "behind", (0.7, 0.0, 0.01 + BLOCK_M / 2 + 0.004))
    block(world, "table", (0.45, -0.2, 0.021))
    settle(world)
    assert world.joint_position("drawer") == pytest.approx(opened_m, abs=0.005)
    ctx = context(world)
    assert holds({"inside": {"object": "in", "container": "drawer"}}, ctx)
    assert not holds({"inside": {"object": "behind", "container": "drawer"}}, ctx)
    assert not holds({"inside": {"object": "table", "container": "drawer"}}, ctx)


def test_inside_a_non_container_is_an_error(world: World) -> None:
    block(world, "a", (0.5, 0.0, 0.021))
    block(world, "b", (0.5, 0.15, 0.021))
    with pytest.raises(ValueError, match="not a container"):
        evaluate({"inside": {"object": "a", "container": "b"}}, context(world))


# ----------------------------------------------------------------------------- joints and buttons
def test_joint_above_and_below(world: World) -> None:
    fixture(world, "drawer", "drawer", (0.7, 0.0), joint=0.1)
    settle(world, 30)
    ctx = context(world)
    assert holds({"joint_above": {"fixture": "drawer", "value": 0.05}}, ctx)
    assert not holds({"joint_above": {"fixture": "drawer", "value": 0.12}}, ctx)
    assert holds({"joint_below": {"fixture": "drawer", "value": 0.12}}, ctx)
    assert not holds({"joint_below": {"fixture": "drawer", "value": 0.05}}, ctx)


def test_joint_predicates_on_the_lid(world: World) -> None:
    fixture(world, "box", "lidbox", (0.5, 0.0), joint=0.0)
    settle(world, 30)
    assert holds({"joint_below": {"fixture": "box", "value": 0.1}}, context(world))
    world.client.resetJointState(world.bodies["box"].uid, 0, 1.2)
    settle(world, 30)
    assert holds({"joint_above": {"fixture": "box", "value": 0.8}}, context(world))
    assert not holds({"joint_below": {"fixture": "box", "value": 0.1}}, context(world))


def test_pressed_is_latched_by_first_press_step(world: World) -> None:
    fixture(world, "red", "button", (0.5, 0.1))
    fixture(world, "blue", "button", (0.5, -0.1))
    settle(world, 30)
    assert world.joint_position("red") < 1e-3  # the cap is up now ...
    ctx = context(world, presses={"red": 57})  # ... but it was pressed at step 57
    assert holds({"pressed": {"button": "red"}}, ctx)
    assert not holds({"pressed": {"button": "blue"}}, ctx)
    assert not holds({"pressed": {"button": "red"}}, context(world))


def test_pressed_in_order_both_orders(world: World) -> None:
    for name, y in (("yellow", 0.1), ("purple", -0.1)):
        fixture(world, name, "button", (0.5, y))
    in_order = {"pressed_in_order": {"buttons": ["yellow", "purple"]}}
    reverse = {"pressed_in_order": {"buttons": ["purple", "yellow"]}}
    ctx = context(world, presses={"yellow": 100, "purple": 300})
    assert holds(in_order, ctx)
    assert not holds(reverse, ctx)
    ctx = context(world, presses={"yellow": 300, "purple": 100})
    assert not holds(in_order, ctx)
    assert holds(reverse, ctx)
    assert not holds(in_order, context(world, presses={"yellow": 100}))  # purple never pressed
    assert not holds(in_order, context(world, presses={"yellow": 100, "purple": 100}))  # not strictly after


# ----------------------------------------------------------------------------- upright / near
def test_upright_flat_true_tilted_false(world: World) -> None:
    block(world, "cube", (0.5, 0.0, 0.021))
    settle(world)
    assert holds({"upright": {"object": "cube"}}, context(world))
    teleport(world, "cube", (0.5, 0.0, 0.1), rpy=(0.6, 0.0, 0.0))
    assert not holds({"upright": {"object": "cube"}}, context(world))  # default 0.3 rad
    assert holds({"upright": {"object": "cube", "max_tilt_rad": 0.7}}, context(world))
    teleport(world, "cube", (0.5, 0.0, 0.1), rpy=(0.0, -0.5, 1.2))  # pitch counts too; yaw does not
    assert not holds({"upright": {"object": "cube"}}, context(world))
    teleport(world, "cube", (0.5, 0.0, 0.1), rpy=(0.0, 0.0, 2.5))
    assert holds({"upright": {"object": "cube"}}, context(world))


def test_upright_cylinder_lying_on_its_side(world: World) -> None:
    cylinder(world, "can", (0.5, 0.0, 0.026))
    cylinder(world, "fallen", (0.5, 0.15, 0.03))
    teleport(world, "fallen", (0.5, 0.15, 0.03), rpy=(math.pi / 2, 0.0, 0.0))
    settle(world)
    ctx = context(world)
    assert holds({"upright": {"object": "can"}}, ctx)
    assert not holds({"upright": {"object": "fallen"}}, ctx)


def test_near_is_horizontal_distance_to_target(world: World) -> None:
    fixture(world, "target", "marker", (0.5, 0.0))
    block(world, "close", (0.51, 0.01, 0.021))
    block(world, "far", (0.6, 0.0, 0.021))
    settle(world, 30)
    ctx = context(world)
    assert holds({"near": {"object": "close", "target": "target"}}, ctx)
    assert not holds({"near": {"object": "far", "target": "target"}}, ctx)
    assert holds({"near": {"object": "far", "target": "target", "radius_m": 0.15}}, ctx)
    teleport(world, "close", (0.51, 0.01, 0.3))  # height does not matter
    assert holds({"near": {"object": "close", "target": "target"}}, context(world))


# ----------------------------------------------------------------------------- combinators
def test_all_any_not(world: World) -> None:
    block(world, "cube", (0.5, 0.0, 0.021))
    settle(world)
    yes = {"on_table": {"object": "cube"}}
    no = {"lifted": {"object": "cube"}}
    ctx = context(world)
    assert holds({"all": [yes, yes]}, ctx)
    assert not holds({"all": [yes, no]}, ctx)
    assert holds({"any": [no, yes]}, ctx)
    assert not holds({"any": [no, no]}, ctx)
    assert holds({"not": no}, ctx)
    assert not holds({"not": yes}, ctx)
    assert holds({"all": [{"not": no}, {"any": [no, {"not": {"not": yes}}]}]}, ctx)
    assert sorted(bodies_in({"all": [yes, {"not": no}]})) == ["cube", "cube"]


# ----------------------------------------------------------------------------- validation
BODIES = {"red_bar": "box", "plate": "plate", "b1": "button", "b2": "button"}


@pytest.mark.parametrize(
    ("expr", "key_path"),
    [
        ({"all": [{"lifted": {"object": "red_bar"}}, {"lifted": {"object": "ghost"}}]}, "success.all[1].lifted.object"),
        ({"any": [{"levitating": {"object": "red_bar"}}]}, "success.any[0]"),
        ({"lifted": {"object": "red_bar", "heigth_m": 0.1}}, "success.lifted.heigth_m"),
        ({"on_top": {"object": "red_bar"}}, "success.on_top.support"),
        ({"not": {"on_top": {"object": "red_bar", "support": "nowhere"}}}, "success.not.on_top.support"),
        ({"all": []}, "success.all"),
        ({"any": {"lifted": {"object": "red_bar"}}}, "success.any"),
        ({"pressed_in_order": {"buttons": "b1"}}, "success.pressed_in_order.buttons"),
        ({"pressed_in_order": {"buttons": ["b1", "b3"]}}, "success.pressed_in_order.buttons"),
        ({"lifted": ["red_bar"]}, "success.lifted"),
        ({"lifted": {"object": "red_bar"}, "upright": {"object": "red_bar"}}, "success"),
        ("lifted", "success"),
    ],
)
def test_validate_predicate_names_the_key_path(expr: Any, key_path: str) -> None:
    with pytest.raises(ValueError) as info:
        validate_predicate(expr, BODIES, key="success")
    message = str(info.value)
    assert message.startswith(f"{key_path}:"), message


def test_validate_predicate_accepts_a_valid_nested_expression() -> None:
    validate_predicate(
        {"all": [{"on_top": {"object": "red_bar", "support": "plate"}},
                 {"not": {"pressed": {"button": "b1"}}},
                 {"any": [{"pressed_in_order": {"buttons": ["b1", "b2"]}}, {"upright": {"object": "red_bar"}}]}]},
        BODIES, key="success",
    )
