# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_two_buttons_in_order
family: button_sequence
heldout: false
description: Press the blue button, then press the red button.
randomisation: red button at x 0.45 to 0.65 m, y -0.2 to 0.2 m, yaw -0.5 to 0.5 rad; blue button at x 0.45 to 0.65 m, y -0.2
  to 0.2 m, yaw -0.5 to 0.5 rad
success_condition: the buttons were first pressed in the order blue button, red button
order_matters: true
objects: []
fixtures:
- name: red_button
  kind: button
  color: red
  description: red button
  place: &id001
    x: [0.45, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.5, 0.5]
- name: blue_button
  kind: button
  color: blue
  description: blue button
  place: *id001
keyframes:
- anchor: blue_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the blue button, go over the blue button]
- anchor: blue_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the blue button, push the blue button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the blue button, lift the gripper off the blue button]
- anchor: red_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the red button, go over the red button]
- anchor: red_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the red button, push the red button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the red button, lift the gripper off the red button]
success:
  pressed_in_order:
    buttons: [blue_button, red_button]
