# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: golden_stack_and_shelve
family: golden
heldout: true
description: Grasp the red block, then place the red block on the blue block and release it, then grasp the blue block, then
  place the blue block on the shelf and release it.
randomisation: shelf at x 0.6 to 0.64 m, y -0.05 to 0.05 m; red block at x 0.42 to 0.5 m, y -0.2 to -0.1 m, yaw -0.4 to 0.4
  rad; blue block at x 0.42 to 0.5 m, y 0.1 to 0.2 m, yaw -0.4 to 0.4 rad; look-alike pink block placed at random
success_condition: the red block rests on the blue block, released; the blue block rests on the shelf, released
order_matters: true
objects:
- name: red_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: red
  description: red block
  place:
    x: [0.42, 0.5]
    y: [-0.2, -0.1]
    yaw: [-0.4, 0.4]
- name: blue_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: blue
  description: blue block
  mass: 0.3
  place:
    x: [0.42, 0.5]
    y: [0.1, 0.2]
    yaw: [-0.4, 0.4]
- name: pink_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: pink
  description: pink block
  distractor: true
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
    yaw: [-0.5, 0.5]
fixtures:
- name: shelf
  kind: shelf
  color: wood
  description: shelf
  place:
    x: [0.6, 0.64]
    y: [-0.05, 0.05]
keyframes:
- anchor: red_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red block, hover over the red block]
- anchor: red_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red block, pick up the red block]
- anchor: red_block
  offset: [0, 0, 0.12]
  subtask: [lift the red block, raise the red block]
- anchor: blue_block
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the red block above the blue block, move the red block over the blue block]
- anchor: blue_block
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the red block on the blue block and release it, set the red block down on the blue block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the blue block]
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
  offset: [0, 0, 0.16]
  subtask: [lift the blue block, raise the blue block]
- anchor: shelf
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the blue block above the shelf, move the blue block over the shelf]
- anchor: shelf
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the blue block on the shelf and release it, set the blue block down on the shelf]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the shelf]
success:
  all:
  - on_top:
      object: red_block
      support: blue_block
  - on_top:
      object: blue_block
      support: shelf
