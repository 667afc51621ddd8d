# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_blue_dial_back
family: knob
heldout: false
description: Turn the blue dial clockwise to the mark and let go.
randomisation: blue dial at x 0.45 to 0.62 m, y -0.18 to 0.18 m, yaw -0.4 to 0.4 rad
success_condition: the blue dial is turned clockwise past 0.16 rad
order_matters: false
objects: []
fixtures:
- name: dial
  kind: knob
  color: blue
  description: blue dial
  joint: 1.0
  place:
    x: [0.45, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.4, 0.4]
keyframes:
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.0]
  gripper: open
  subtask: [move the gripper above the blue dial, hover over the blue dial]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 1.0]
  gripper: close
  subtask: [grasp the blue dial, close the gripper on the blue dial's grip]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.4]
  subtask: [start turning the blue dial clockwise, turn the blue dial part of the way]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, -0.2]
  gripper: open
  subtask: [turn the blue dial clockwise to the mark and let go, finish turning the blue dial and release it]
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, -0.2]
  subtask: [move the gripper up, retreat from the blue dial]
success:
  joint_below:
    fixture: dial
    value: 0.16
