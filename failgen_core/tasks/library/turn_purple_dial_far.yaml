# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_purple_dial_far
family: knob
heldout: false
description: Turn the purple dial counter-clockwise to the mark and let go.
randomisation: purple dial at x 0.45 to 0.62 m, y -0.18 to 0.18 m, yaw -0.4 to 0.4 rad
success_condition: the purple dial is turned counter-clockwise past 0.59 rad
order_matters: false
objects: []
fixtures:
- name: dial
  kind: knob
  color: purple
  description: purple dial
  joint: -0.6
  place:
    x: [0.45, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.4, 0.4]
keyframes:
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, -0.6]
  gripper: open
  subtask: [move the gripper above the purple dial, hover over the purple dial]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, -0.6]
  gripper: close
  subtask: [grasp the purple dial, close the gripper on the purple dial's grip]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.25]
  subtask: [start turning the purple dial counter-clockwise, turn the purple dial part of the way]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 1.1]
  gripper: open
  subtask: [turn the purple dial counter-clockwise to the mark and let go, finish turning the purple dial and release it]
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.1]
  subtask: [move the gripper up, retreat from the purple dial]
success:
  joint_above:
    fixture: dial
    value: 0.59
