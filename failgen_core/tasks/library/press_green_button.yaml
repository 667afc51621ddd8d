# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_green_button
family: button
heldout: false
description: Press the green button.
randomisation: green button at x 0.45 to 0.65 m, y -0.2 to 0.2 m, yaw -0.5 to 0.5 rad; yellow button at x 0.45 to 0.65 m,
  y -0.2 to 0.2 m, yaw -0.5 to 0.5 rad
success_condition: the green button was pressed
order_matters: false
objects: []
fixtures:
- name: green_button
  kind: button
  color: green
  description: green button
  place: &id001
    x: [0.45, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.5, 0.5]
- name: yellow_button
  kind: button
  color: yellow
  description: yellow button
  place: *id001
keyframes:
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
success:
  all:
  - pressed:
      button: green_button
  - not:
      pressed:
        button: yellow_button
