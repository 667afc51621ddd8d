# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_dial_then_open_drawer
family: knob
heldout: false
description: Turn the orange dial counter-clockwise to the mark and let go, then pull the drawer open and let go of the handle.
randomisation: drawer at x 0.68 to 0.72 m, y 0.1 to 0.16 m, yaw -0.1 to 0.1 rad; orange dial at x 0.45 to 0.55 m, y -0.25
  to -0.12 m, yaw -0.3 to 0.3 rad
success_condition: the orange dial is turned counter-clockwise past 0.77 rad; the drawer is pulled out at least 10 cm
order_matters: false
objects: []
fixtures:
- name: drawer
  kind: drawer
  color: white
  description: drawer
  place:
    x: [0.68, 0.72]
    y: [0.1, 0.16]
    yaw: [-0.1, 0.1]
- name: dial
  kind: knob
  color: orange
  description: orange dial
  place:
    x: [0.45, 0.55]
    y: [-0.25, -0.12]
    yaw: [-0.3, 0.3]
keyframes:
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 0.0]
  gripper: open
  subtask: [move the gripper above the orange dial, hover over the orange dial]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.0]
  gripper: close
  subtask: [grasp the orange dial, close the gripper on the orange dial's grip]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.55]
  subtask: [start turning the orange dial counter-clockwise, turn the orange dial part of the way]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 1.1]
  gripper: open
  subtask: [turn the orange dial counter-clockwise to the mark and let go, finish turning the orange dial and release it]
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.1]
  subtask: [move the gripper up, retreat from the orange dial]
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
  - joint_above:
      fixture: dial
      value: 0.77
  - joint_above:
      fixture: drawer
      value: 0.1
