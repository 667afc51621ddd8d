# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_orange_block_in_tray
family: place_in
heldout: false
description: Grasp the orange block, then lower the orange block into the white tray and release it.
randomisation: white tray at x 0.5 to 0.65 m, y -0.2 to 0.2 m, yaw -0.3 to 0.3 rad; orange block at x 0.42 to 0.62 m, y -0.22
  to 0.22 m, yaw -0.5 to 0.5 rad; look-alike red block placed at random
success_condition: the orange block is inside the white tray, released
order_matters: true
objects:
- name: orange_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: orange
  description: orange block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: red_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: red
  description: red block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures:
- name: tray
  kind: tray
  color: white
  description: white tray
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.3, 0.3]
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
- anchor: tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the orange block above the white tray, move the orange block over the white tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the orange block into the white tray and release it, drop the orange block in the white tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white tray]
success:
  inside:
    object: orange_block
    container: tray
