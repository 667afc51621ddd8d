# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: push_yellow_block_to_target
family: push
heldout: false
description: Push the yellow block onto the blue target square.
randomisation: blue target square at x -0.01 to 0.01 m, y 0.13 to 0.17 m, yaw 0 rad from the yellow block; yellow block at
  x 0.45 to 0.6 m, y -0.2 to 0.05 m, yaw -0.3 to 0.3 rad; look-alike orange block placed at random
success_condition: the yellow block lies within 3 cm of the blue target square
order_matters: false
objects:
- name: yellow_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: yellow
  description: yellow block
  place:
    x: [0.45, 0.6]
    y: [-0.2, 0.05]
    yaw: [-0.3, 0.3]
  friction: 0.5
- name: orange_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: orange
  description: orange block
  distractor: true
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
    yaw: [-0.5, 0.5]
fixtures:
- name: target
  kind: marker
  color: blue
  description: blue target square
  place:
    relative_to: yellow_block
    x: [-0.01, 0.01]
    y: [0.13, 0.17]
    yaw: 0.0
keyframes:
- anchor: yellow_block
  offset: [0, -0.0625, 0.1]
  gripper: close
  subtask: [move the closed gripper behind the yellow block, close the gripper and go behind the object]
- anchor: yellow_block
  offset: [0, -0.0575, 0.0]
  subtask: [lower the gripper next to the yellow block, bring the gripper down beside the object]
- anchor: target
  offset: [0, -0.0385, 0.02]
  speed_mps: 0.12
  subtask: [push the yellow block onto the blue target square, slide the yellow block to the blue target square]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [lift the gripper away, retreat upwards]
success:
  near:
    object: yellow_block
    target: target
    radius_m: 0.03
