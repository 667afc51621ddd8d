# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: close_half_open_drawer
family: drawer_close
heldout: false
description: Push the black drawer closed.
randomisation: black drawer at x 0.66 to 0.72 m, y -0.12 to 0.12 m, yaw -0.15 to 0.15 rad
success_condition: the black drawer is pushed in to within 3 cm of closed
order_matters: false
objects: []
fixtures:
- name: drawer
  kind: drawer
  color: black
  description: black drawer
  joint: 0.08
  place:
    x: [0.66, 0.72]
    y: [-0.12, 0.12]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: drawer
  point: handle
  offset: [-0.04, 0, 0.1]
  gripper: close
  subtask: [close the gripper in front of the black drawer handle, move the closed gripper before the handle]
- anchor: drawer
  point: handle
  offset: [-0.035, 0, 0.0]
  subtask: [lower the gripper to the handle, bring the gripper down to handle height]
- anchor: drawer
  point: handle
  offset: [0.065, 0, 0.0]
  subtask: [push the black drawer closed, shove the black drawer back in]
- anchor: gripper
  offset: [-0.03, 0, 0.1]
  subtask: [move the gripper away from the black drawer, retreat upwards]
success:
  joint_below:
    fixture: drawer
    value: 0.03
