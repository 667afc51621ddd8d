# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: clear_block_and_cylinder_onto_plate
family: clear
heldout: false
description: Grasp the blue block, then place the blue block on the plate and release it, then grasp the pink block, then
  place the pink block on the blue block and release it.
randomisation: plate at x 0.6 to 0.66 m, y -0.05 to 0.05 m; blue block at x 0.38 to 0.5 m, y -0.22 to -0.1 m, yaw -0.4 to
  0.4 rad; pink block at x 0.38 to 0.5 m, y 0.1 to 0.22 m, yaw -0.4 to 0.4 rad
success_condition: the blue block rests on the plate, released; the pink block rests on the blue block, released
order_matters: true
objects:
- name: blue_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: blue
  description: blue block
  place:
    x: [0.38, 0.5]
    y: [-0.22, -0.1]
    yaw: [-0.4, 0.4]
- name: pink_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: pink
  description: pink block
  place:
    x: [0.38, 0.5]
    y: [0.1, 0.22]
    yaw: [-0.4, 0.4]
fixtures:
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.6, 0.66]
    y: [-0.05, 0.05]
keyframes:
- anchor: blue_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue block, hover over the blue block]
- anchor: blue_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the blue block, pick up the blue block]
- anchor: blue_block
  offset: [0, 0, 0.12]
  subtask: [lift the blue block, raise the blue block]
- anchor: plate
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the blue block above the plate, move the blue block over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the blue block on the plate and release it, set the blue block down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
- anchor: pink_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the pink block, hover over the pink block]
- anchor: pink_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the pink block, pick up the pink block]
- anchor: pink_block
  offset: [0, 0, 0.12]
  subtask: [lift the pink block, raise the pink block]
- anchor: blue_block
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the pink block above the blue block, move the pink block over the blue block]
- anchor: blue_block
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the pink block on the blue block and release it, set the pink block down on the blue block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the blue block]
success:
  all:
  - on_top:
      object: blue_block
      support: plate
  - on_top:
      object: pink_block
      support: blue_block
