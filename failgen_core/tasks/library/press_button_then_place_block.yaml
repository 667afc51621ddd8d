# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: press_button_then_place_block
family: button_place
heldout: false
description: Press the green button, then grasp the red block, then place the red block on the plate and release it.
randomisation: green button at x 0.45 to 0.6 m, y -0.22 to -0.1 m, yaw -0.5 to 0.5 rad; plate at x 0.58 to 0.66 m, y -0.05
  to 0.12 m; red block at x 0.42 to 0.55 m, y 0.05 to 0.22 m, yaw -0.4 to 0.4 rad
success_condition: the green button was pressed; the red block rests on the plate, released
order_matters: true
objects:
- name: red_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: red
  description: red block
  place:
    x: [0.42, 0.55]
    y: [0.05, 0.22]
    yaw: [-0.4, 0.4]
fixtures:
- name: green_button
  kind: button
  color: green
  description: green button
  place:
    x: [0.45, 0.6]
    y: [-0.22, -0.1]
    yaw: [-0.5, 0.5]
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.58, 0.66]
    y: [-0.05, 0.12]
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
- anchor: red_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red block, hover over the red block]
- anchor: red_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red block, pick up the red block]
- anchor: red_block
  offset: [0, 0, 0.12]
  subtask: [lift the red block, raise the red block]
- anchor: plate
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the red block above the plate, move the red block over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the red block on the plate and release it, set the red block down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
success:
  all:
  - pressed:
      button: green_button
  - on_top:
      object: red_block
      support: plate
