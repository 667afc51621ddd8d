# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: stack_three_colour_tower
family: stack
heldout: false
description: Grasp the yellow block, then place the yellow block on the brown block and release it, then grasp the cyan block,
  then place the cyan block on the yellow block and release it.
randomisation: brown block at x 0.45 to 0.6 m, y -0.2 to 0.2 m, yaw -0.5 to 0.5 rad; yellow block at x 0.42 to 0.62 m, y -0.22
  to 0.22 m, yaw -0.5 to 0.5 rad; cyan block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to 0.5 rad
success_condition: the yellow block rests on the brown block, released; the cyan block rests on the yellow block, released
order_matters: true
objects:
- name: brown_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: brown
  description: brown block
  mass: 0.3
  place:
    x: [0.45, 0.6]
    y: [-0.2, 0.2]
    yaw: [-0.5, 0.5]
- name: yellow_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: yellow
  description: yellow block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: cyan_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: cyan
  description: cyan block
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: yellow_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow block, hover over the yellow block]
- anchor: yellow_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the yellow block, pick up the yellow block]
- anchor: yellow_block
  offset: [0, 0, 0.12]
  subtask: [lift the yellow block, raise the yellow block]
- anchor: brown_block
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the yellow block above the brown block, move the yellow block over the brown block]
- anchor: brown_block
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the yellow block on the brown block and release it, set the yellow block down on the brown block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the brown block]
- anchor: cyan_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the cyan block, hover over the cyan block]
- anchor: cyan_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the cyan block, pick up the cyan block]
- anchor: cyan_block
  offset: [0, 0, 0.12]
  subtask: [lift the cyan block, raise the cyan block]
- anchor: yellow_block
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the cyan block above the yellow block, move the cyan block over the yellow block]
- anchor: yellow_block
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the cyan block on the yellow block and release it, set the cyan block down on the yellow block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the yellow block]
success:
  all:
  - on_top:
      object: yellow_block
      support: brown_block
  - on_top:
      object: cyan_block
      support: yellow_block
