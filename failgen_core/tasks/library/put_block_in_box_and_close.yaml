# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_block_in_box_and_close
family: box_store
heldout: false
description: Grasp the blue block, then lower the blue block into the box and release it, then push the lid shut.
randomisation: box at x 0.55 to 0.62 m, y 0.05 to 0.15 m, yaw -0.15 to 0.15 rad; blue block at x 0.42 to 0.55 m, y -0.25 to
  -0.1 m, yaw -0.4 to 0.4 rad; look-alike cyan block placed at random
success_condition: the blue block is inside the box, released; the box's lid is shut (below 0.15 rad)
order_matters: true
objects:
- name: blue_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: blue
  description: blue block
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
    yaw: [-0.4, 0.4]
- name: cyan_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: cyan
  description: cyan block
  distractor: true
  place:
    x: [0.4, 0.5]
    y: [-0.25, 0.25]
    yaw: [-0.4, 0.4]
fixtures:
- name: box
  kind: lidbox
  color: orange
  description: box
  joint: 1.3
  place:
    x: [0.55, 0.62]
    y: [0.05, 0.15]
    yaw: [-0.15, 0.15]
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
  offset: [0, 0, 0.16]
  subtask: [lift the blue block, raise the blue block]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.14]
  subtask: [carry the blue block above the box, move the blue block over the open box]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.03]
  gripper: open
  subtask: [lower the blue block into the box and release it, drop the blue block in the box]
- anchor: gripper
  offset: [0, 0, 0.16]
  subtask: [move the gripper up, retreat from the box]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.08
  offset: [0, 0, 0.1]
  gripper: close
  subtask: [close the gripper and move it over the back of the lid, go above and behind the open lid]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.08
  subtask: [lower the gripper behind the lid, descend behind the lid]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.01
  subtask: [touch the back of the lid, bring the gripper against the lid]
- anchor: box
  point: lid_arc
  angle: 0.7
  normal: 0.005
  subtask: [push the lid down part of the way, start closing the lid]
- anchor: box
  point: lid_arc
  angle: 0.25
  normal: 0.015
  subtask: [push the lid shut, close the box's lid]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the box]
success:
  all:
  - inside:
      object: blue_block
      container: box
  - joint_below:
      fixture: box
      value: 0.15
