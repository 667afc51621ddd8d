# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: open_white_drawer
family: drawer_open
heldout: false
description: Pull the white drawer open and let go of the handle.
randomisation: white drawer at x 0.66 to 0.72 m, y -0.12 to 0.12 m, yaw -0.15 to 0.15 rad
success_condition: the white drawer is pulled out at least 10 cm
order_matters: false
objects: []
fixtures:
- name: drawer
  kind: drawer
  color: white
  description: white drawer
  place:
    x: [0.66, 0.72]
    y: [-0.12, 0.12]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: drawer
  point: handle
  offset: [0, 0, 0.1]
  gripper: open
  subtask: [move the gripper above the white drawer handle, bring the open gripper over the handle]
- anchor: drawer
  point: handle
  offset: [0, 0, 0.01]
  gripper: close
  subtask: [grasp the white drawer handle, lower the gripper and close it on the handle]
- anchor: drawer
  point: handle
  offset: [-0.14, 0, 0.01]
  gripper: open
  reach_tolerance_m: 0.03
  reach_why: the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured)
  subtask: [pull the white drawer open and let go of the handle, pull the handle towards the robot and release it]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up and away from the white drawer, retreat upwards]
success:
  joint_above:
    fixture: drawer
    value: 0.1
