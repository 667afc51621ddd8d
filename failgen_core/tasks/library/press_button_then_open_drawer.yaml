# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_button_then_open_drawer
family: press_and_open
heldout: true
description: Press the yellow button, then pull the drawer open and let go of the handle.
randomisation: drawer at x 0.68 to 0.72 m, y 0.1 to 0.16 m, yaw -0.1 to 0.1 rad; yellow button at x 0.45 to 0.55 m, y -0.25
  to -0.12 m, yaw -0.5 to 0.5 rad
success_condition: the yellow button was pressed; the drawer is pulled out at least 10 cm
order_matters: false
objects: []
fixtures:
- name: drawer
  kind: drawer
  color: brown
  description: drawer
  place:
    x: [0.68, 0.72]
    y: [0.1, 0.16]
    yaw: [-0.1, 0.1]
- name: yellow_button
  kind: button
  color: yellow
  description: yellow button
  place:
    x: [0.45, 0.55]
    y: [-0.25, -0.12]
    yaw: [-0.5, 0.5]
keyframes:
- anchor: yellow_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the yellow button, go over the yellow button]
- anchor: yellow_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the yellow button, push the yellow button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the yellow button, lift the gripper off the yellow button]
- anchor: drawer
  point: handle
  offset: [0, 0, 0.1]
  gripper: open
  subtask: [move the gripper above the drawer handle, bring the open gripper over the handle]
- anchor: drawer
  point: handle
  offset: [0, 0, 0.01]
  gripper: close
  subtask: [grasp the drawer handle, lower the gripper and close it on the handle]
- anchor: drawer
  point: handle
  offset: [-0.14, 0, 0.01]
  gripper: open
  reach_tolerance_m: 0.03
  reach_why: the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured)
  subtask: [pull the drawer open and let go of the handle, pull the handle towards the robot and release it]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up and away from the drawer, retreat upwards]
success:
  all:
  - pressed:
      button: yellow_button
  - joint_above:
      fixture: drawer
      value: 0.1
