# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: turn_dial_then_press_button
family: knob
heldout: false
description: Turn the yellow dial counter-clockwise to the mark and let go, then press the green button.
randomisation: yellow dial at x 0.45 to 0.58 m, y 0.08 to 0.22 m, yaw -0.3 to 0.3 rad; green button at x 0.45 to 0.6 m, y
  -0.22 to -0.08 m, yaw -0.5 to 0.5 rad
success_condition: the yellow dial is turned counter-clockwise past 0.7 rad; the green button was pressed
order_matters: false
objects: []
fixtures:
- name: dial
  kind: knob
  color: yellow
  description: yellow dial
  place:
    x: [0.45, 0.58]
    y: [0.08, 0.22]
    yaw: [-0.3, 0.3]
- name: button
  kind: button
  color: green
  description: green button
  place:
    x: [0.45, 0.6]
    y: [-0.22, -0.08]
    yaw: [-0.5, 0.5]
keyframes:
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 0.0]
  gripper: open
  subtask: [move the gripper above the yellow dial, hover over the yellow dial]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.0]
  gripper: close
  subtask: [grasp the yellow dial, close the gripper on the yellow dial's grip]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.5]
  subtask: [start turning the yellow dial counter-clockwise, turn the yellow dial part of the way]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 1.0]
  gripper: open
  subtask: [turn the yellow dial counter-clockwise to the mark and let go, finish turning the yellow dial and release it]
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.0]
  subtask: [move the gripper up, retreat from the yellow dial]
- anchor: button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the green button, go over the green button]
- anchor: button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the green button, push the green button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the green button, lift the gripper off the green button]
success:
  all:
  - joint_above:
      fixture: dial
      value: 0.7
  - pressed:
      button: button
