# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: close_wide_open_lid
family: lid_close
heldout: false
description: Push the lid shut.
randomisation: blue box at x 0.5 to 0.6 m, y -0.15 to 0.15 m, yaw -0.2 to 0.2 rad
success_condition: the blue box's lid is shut (below 0.15 rad)
order_matters: false
objects: []
fixtures:
- name: box
  kind: lidbox
  color: blue
  description: blue box
  place:
    x: [0.5, 0.6]
    y: [-0.15, 0.15]
    yaw: [-0.2, 0.2]
  joint: 1.35
keyframes:
- anchor: box
  point: lid_arc
  angle: 1.35
  normal: 0.08
  offset: [0, 0, 0.1]
  gripper: close
  subtask: [close the gripper and move it over the back of the lid, go above and behind the open lid]
- anchor: box
  point: lid_arc
  angle: 1.35
  normal: 0.08
  subtask: [lower the gripper behind the lid, descend behind the lid]
- anchor: box
  point: lid_arc
  angle: 1.35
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
  subtask: [push the lid shut, close the blue box's lid]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the blue box]
success:
  joint_below:
    fixture: box
    value: 0.15
