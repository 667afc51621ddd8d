# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: open_grey_drawer
family: drawer_open
heldout: false
description: Pull the grey drawer open and let go of the handle.
randomisation: grey drawer at x 0.68 to 0.72 m, y -0.15 to 0.15 m, yaw -0.2 to 0.2 rad
success_condition: the grey drawer is pulled out at least 10 cm
order_matters: false
objects: []
fixtures:
- name: drawer
  kind: drawer
  color: grey
  description: grey drawer
  place:
    x: [0.68, 0.72]
    y: [-0.15, 0.15]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: drawer
  point: handle
  offset: [0, 0, 0.1]
  gripper: open
  subtask: [move the gripper above the grey drawer handle, bring the open gripper over the handle]
- anchor: drawer
  point: handle
  offset: [0, 0, 0.01]
  gripper: close
  subtask: [grasp the grey drawer handle, lower the gripper and close it on the handle]
- anchor: drawer
  point: handle
  offset: [-0.14, 0, 0.01]
  gripper: open
  reach_tolerance_m: 0.03
  reach_why: the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured)
  subtask: [pull the grey drawer open and let go of the handle, pull the handle towards the robot and release it]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up and away from the grey drawer, retreat upwards]
success:
  joint_above:
    fixture: drawer
    value: 0.1
