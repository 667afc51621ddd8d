# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: push_red_block_to_target
family: push
heldout: false
description: Push the red block onto the yellow target square.
randomisation: yellow target square at x -0.01 to 0.01 m, y 0.13 to 0.17 m, yaw 0 rad from the red block; red block at x 0.45
  to 0.6 m, y -0.2 to 0.05 m, yaw -0.3 to 0.3 rad
success_condition: the red block lies within 3 cm of the yellow target square
order_matters: false
objects:
- name: red_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: red
  description: red block
  place:
    x: [0.45, 0.6]
    y: [-0.2, 0.05]
    yaw: [-0.3, 0.3]
  friction: 0.5
fixtures:
- name: target
  kind: marker
  color: yellow
  description: yellow target square
  place:
    relative_to: red_block
    x: [-0.01, 0.01]
    y: [0.13, 0.17]
    yaw: 0.0
keyframes:
- anchor: red_block
  offset: [0, -0.06, 0.1]
  gripper: close
  subtask: [move the closed gripper behind the red block, close the gripper and go behind the object]
- anchor: red_block
  offset: [0, -0.055, 0.0]
  subtask: [lower the gripper next to the red block, bring the gripper down beside the object]
- anchor: target
  offset: [0, -0.036, 0.02]
  speed_mps: 0.12
  subtask: [push the red block onto the yellow target square, slide the red block to the yellow target square]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [lift the gripper away, retreat upwards]
success:
  near:
    object: red_block
    target: target
    radius_m: 0.03
