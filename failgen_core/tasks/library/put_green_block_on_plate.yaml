# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_green_block_on_plate
family: place_on
heldout: false
description: Grasp the green block, then place the green block on the plate and release it.
randomisation: plate at x 0.5 to 0.65 m, y -0.2 to 0.2 m; green block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to
  0.5 rad; look-alike yellow block placed at random
success_condition: the green block rests on the plate, released
order_matters: true
objects:
- name: green_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: green
  description: green block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: yellow_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: yellow
  description: yellow block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures:
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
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
  offset: [0, 0, 0.12]
  subtask: [lift the green block, raise the green block]
- anchor: plate
  point: top
  offset: [0, 0, 0.1485]
  subtask: [carry the green block above the plate, move the green block over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.0285]
  gripper: open
  subtask: [place the green block on the plate and release it, set the green block down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
success:
  on_top:
    object: green_block
    support: plate
