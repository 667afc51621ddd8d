# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: slide_purple_block_far
family: push
heldout: false
description: Push the purple block onto the white target square.
randomisation: white target square at x -0.01 to 0.01 m, y 0.17 to 0.2 m, yaw 0 rad from the purple block; purple block at
  x 0.45 to 0.58 m, y -0.22 to 0 m, yaw -0.3 to 0.3 rad
success_condition: the purple block lies within 3 cm of the white target square
order_matters: false
objects:
- name: purple_block
  shape: box
  size: [0.045, 0.045, 0.04]
  color: purple
  description: purple block
  place:
    x: [0.45, 0.58]
    y: [-0.22, 0.0]
    yaw: [-0.3, 0.3]
  friction: 0.5
fixtures:
- name: target
  kind: marker
  color: white
  description: white target square
  place:
    relative_to: purple_block
    x: [-0.01, 0.01]
    y: [0.17, 0.2]
    yaw: 0.0
keyframes:
- anchor: purple_block
  offset: [0, -0.06, 0.1]
  gripper: close
  subtask: [move the closed gripper behind the purple block, close the gripper and go behind the object]
- anchor: purple_block
  offset: [0, -0.055, 0.0]
  subtask: [lower the gripper next to the purple block, bring the gripper down beside the object]
- anchor: target
  offset: [0, -0.036, 0.02]
  speed_mps: 0.12
  subtask: [push the purple block onto the white target square, slide the purple block to the white target square]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [lift the gripper away, retreat upwards]
success:
  near:
    object: purple_block
    target: target
    radius_m: 0.03
