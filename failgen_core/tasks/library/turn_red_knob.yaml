# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_red_knob
family: knob
heldout: false
description: Turn the red knob counter-clockwise to the mark and let go.
randomisation: red knob at x 0.45 to 0.62 m, y -0.18 to 0.18 m, yaw -0.4 to 0.4 rad; blue knob at x 0.45 to 0.62 m, y -0.18
  to 0.18 m, yaw -0.4 to 0.4 rad
success_condition: the red knob is turned counter-clockwise past 0.84 rad
order_matters: false
objects: []
fixtures:
- name: red_knob
  kind: knob
  color: red
  description: red knob
  place: &id001
    x: [0.45, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.4, 0.4]
- name: blue_knob
  kind: knob
  color: blue
  description: blue knob
  place: *id001
keyframes:
- anchor: red_knob
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 0.0]
  gripper: open
  subtask: [move the gripper above the red knob, hover over the red knob]
- anchor: red_knob
  point: grip
  rpy: [3.14159265, 0, 0.0]
  gripper: close
  subtask: [grasp the red knob, close the gripper on the red knob's grip]
- anchor: red_knob
  point: grip
  rpy: [3.14159265, 0, 0.6]
  subtask: [start turning the red knob counter-clockwise, turn the red knob part of the way]
- anchor: red_knob
  point: grip
  rpy: [3.14159265, 0, 1.2]
  gripper: open
  subtask: [turn the red knob counter-clockwise to the mark and let go, finish turning the red knob and release it]
- anchor: red_knob
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.2]
  subtask: [move the gripper up, retreat from the red knob]
success:
  joint_above:
    fixture: red_knob
    value: 0.84
