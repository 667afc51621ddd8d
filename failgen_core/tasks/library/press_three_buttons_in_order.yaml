# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_three_buttons_in_order
family: button_sequence
heldout: false
description: Press the orange button, then press the green button, then press the white button.
randomisation: green button at x 0.45 to 0.52 m, y -0.22 to -0.12 m, yaw -0.5 to 0.5 rad; white button at x 0.55 to 0.62 m,
  y -0.06 to 0.06 m, yaw -0.5 to 0.5 rad; orange button at x 0.45 to 0.52 m, y 0.12 to 0.22 m, yaw -0.5 to 0.5 rad
success_condition: the buttons were first pressed in the order orange button, green button, white button
order_matters: true
objects: []
fixtures:
- name: green_button
  kind: button
  color: green
  description: green button
  place:
    x: [0.45, 0.52]
    y: [-0.22, -0.12]
    yaw: [-0.5, 0.5]
- name: white_button
  kind: button
  color: white
  description: white button
  place:
    x: [0.55, 0.62]
    y: [-0.06, 0.06]
    yaw: [-0.5, 0.5]
- name: orange_button
  kind: button
  color: orange
  description: orange button
  place:
    x: [0.45, 0.52]
    y: [0.12, 0.22]
    yaw: [-0.5, 0.5]
keyframes:
- anchor: orange_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the orange button, go over the orange button]
- anchor: orange_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the orange button, push the orange button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the orange button, lift the gripper off the orange button]
- anchor: green_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the green button, go over the green button]
- anchor: green_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the green button, push the green button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the green button, lift the gripper off the green button]
- anchor: white_button
  point: top
  offset: [0, 0, 0.08]
  gripper: close
  subtask: [move the closed gripper above the white button, go over the white button]
- anchor: white_button
  point: top
  offset: [0, 0, -0.004]
  subtask: [press the white button, push the white button down]
- anchor: gripper
  offset: [0, 0, 0.08]
  subtask: [move up from the white button, lift the gripper off the white button]
success:
  pressed_in_order:
    buttons: [orange_button, green_button, white_button]
