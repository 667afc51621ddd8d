# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_button_then_close_lid
family: press_and_open
heldout: true
description: Press the blue button, then push the lid shut.
randomisation: box at x 0.55 to 0.6 m, y 0.05 to 0.15 m, yaw -0.15 to 0.15 rad; blue button at x 0.45 to 0.55 m, y -0.25 to
  -0.12 m, yaw -0.5 to 0.5 rad
success_condition: the blue button was pressed; the box's lid is shut (below 0.15 rad)
order_matters: false
objects: []
fixtures:
- name: box
  kind: lidbox
  color: orange
  description: box
  joint: 1.2
  place:
    x: [0.55, 0.6]
    y: [0.05, 0.15]
    yaw: [-0.15, 0.15]
- name: blue_button
  kind: button
  color: blue
  description: blue button
  place:
    x: [0.45, 0.55]
    y: [-0.25, -0.12]
    yaw: [-0.5, 0.5]
keyframes:
- anchor: blue_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the blue button, go over the blue button]
- anchor: blue_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the blue button, push the blue button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the blue button, lift the gripper off the blue button]
- anchor: box
  point: lid_arc
  angle: 1.2
  normal: 0.08
  offset: [0, 0, 0.1]
  gripper: close
  subtask: [close the gripper and move it over the back of the lid, go above and behind the open lid]
- anchor: box
  point: lid_arc
  angle: 1.2
  normal: 0.08
  subtask: [lower the gripper behind the lid, descend behind the lid]
- anchor: box
  point: lid_arc
  angle: 1.2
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
  - pressed:
      button: blue_button
  - joint_below:
      fixture: box
      value: 0.15
