# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_green_knob_clockwise
family: knob
heldout: false
description: Turn the green knob clockwise to the mark and let go.
randomisation: green knob at x 0.45 to 0.62 m, y -0.18 to 0.18 m, yaw -0.4 to 0.4 rad; white knob at x 0.45 to 0.62 m, y -0.18
  to 0.18 m, yaw -0.4 to 0.4 rad
success_condition: the green knob is turned clockwise past -0.91 rad
order_matters: false
objects: []
fixtures:
- name: green_knob
  kind: knob
  color: green
  description: green knob
  place: &id001
    x: [0.45, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.4, 0.4]
- name: white_knob
  kind: knob
  color: white
  description: white knob
  place: *id001
keyframes:
- anchor: green_knob
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 0.0]
  gripper: open
  subtask: [move the gripper above the green knob, hover over the green knob]
- anchor: green_knob
  point: grip
  rpy: [3.14159265, 0, 0.0]
  gripper: close
  subtask: [grasp the green knob, close the gripper on the green knob's grip]
- anchor: green_knob
  point: grip
  rpy: [3.14159265, 0, -0.65]
  subtask: [start turning the green knob clockwise, turn the green knob part of the way]
- anchor: green_knob
  point: grip
  rpy: [3.14159265, 0, -1.3]
  gripper: open
  subtask: [turn the green knob clockwise to the mark and let go, finish turning the green knob and release it]
- anchor: green_knob
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, -1.3]
  subtask: [move the gripper up, retreat from the green knob]
success:
  joint_below:
    fixture: green_knob
    value: -0.91
