# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: sort_blocks_by_colour
family: sort
heldout: false
description: Grasp the orange block, then lower the orange block into the orange tray and release it, then grasp the purple
  block, then lower the purple block into the purple tray and release it.
randomisation: purple tray at x 0.62 to 0.68 m, y 0.15 to 0.21 m, yaw -0.2 to 0.2 rad; orange tray at x 0.62 to 0.68 m, y
  -0.21 to -0.15 m, yaw -0.2 to 0.2 rad; orange block at x 0.36 to 0.5 m, y -0.12 to 0.12 m, yaw -0.4 to 0.4 rad; purple block
  at x 0.36 to 0.5 m, y -0.12 to 0.12 m, yaw -0.4 to 0.4 rad
success_condition: the orange block is inside the orange tray, released; the purple block is inside the purple tray, released
order_matters: true
objects:
- name: orange_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: orange
  description: orange block
  place:
    x: [0.36, 0.5]
    y: [-0.12, 0.12]
    yaw: [-0.4, 0.4]
- name: purple_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: purple
  description: purple block
  place:
    x: [0.36, 0.5]
    y: [-0.12, 0.12]
    yaw: [-0.4, 0.4]
fixtures:
- name: purple_tray
  kind: tray
  color: purple
  description: purple tray
  place:
    x: [0.62, 0.68]
    y: [0.15, 0.21]
    yaw: [-0.2, 0.2]
- name: orange_tray
  kind: tray
  color: orange
  description: orange tray
  place:
    x: [0.62, 0.68]
    y: [-0.21, -0.15]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: orange_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the orange block, hover over the orange block]
- anchor: orange_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the orange block, pick up the orange block]
- anchor: orange_block
  offset: [0, 0, 0.12]
  subtask: [lift the orange block, raise the orange block]
- anchor: orange_tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the orange block above the orange tray, move the orange block over the orange tray]
- anchor: orange_tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the orange block into the orange tray and release it, drop the orange block in the orange tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the orange tray]
- anchor: purple_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the purple block, hover over the purple block]
- anchor: purple_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the purple block, pick up the purple block]
- anchor: purple_block
  offset: [0, 0, 0.12]
  subtask: [lift the purple block, raise the purple block]
- anchor: purple_tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the purple block above the purple tray, move the purple block over the purple tray]
- anchor: purple_tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the purple block into the purple tray and release it, drop the purple block in the purple tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the purple tray]
success:
  all:
  - inside:
      object: orange_block
      container: orange_tray
  - inside:
      object: purple_block
      container: purple_tray
