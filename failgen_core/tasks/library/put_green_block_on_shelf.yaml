# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_green_block_on_shelf
family: shelf
heldout: true
description: Grasp the green block, then place the green block on the grey shelf and release it.
randomisation: grey shelf at x 0.58 to 0.64 m, y -0.15 to 0.15 m, yaw -0.2 to 0.2 rad; green block at x 0.4 to 0.5 m, y -0.22
  to 0.22 m, yaw -0.5 to 0.5 rad; look-alike cyan block placed at random
success_condition: the green block rests on the grey shelf, released
order_matters: true
objects:
- name: green_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: green
  description: green block
  place:
    x: [0.4, 0.5]
    y: [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: cyan_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: cyan
  description: cyan block
  distractor: true
  place:
    x: [0.4, 0.5]
    y: [-0.22, 0.22]
    yaw: [-0.5, 0.5]
fixtures:
- name: shelf
  kind: shelf
  color: grey
  description: grey shelf
  place:
    x: [0.58, 0.64]
    y: [-0.15, 0.15]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: green_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green block, hover over the green block]
- anchor: green_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the green block, pick up the green block]
- anchor: green_block
  offset: [0, 0, 0.16]
  subtask: [lift the green block, raise the green block]
- anchor: shelf
  point: top
  offset: [0, 0, 0.1485]
  subtask: [carry the green block above the grey shelf, move the green block over the grey shelf]
- anchor: shelf
  point: top
  offset: [0, 0, 0.0285]
  gripper: open
  subtask: [place the green block on the grey shelf and release it, set the green block down on the grey shelf]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the grey shelf]
success:
  on_top:
    object: green_block
    support: shelf
