# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: place_cylinder_then_press_button
family: button_place
heldout: false
description: Grasp the blue cylinder, then lower the blue cylinder into the tray and release it, then press the red button.
randomisation: red button at x 0.45 to 0.6 m, y -0.22 to -0.1 m, yaw -0.5 to 0.5 rad; tray at x 0.58 to 0.66 m, y -0.02 to
  0.12 m, yaw -0.2 to 0.2 rad; blue cylinder at x 0.42 to 0.55 m, y 0.05 to 0.22 m
success_condition: the blue cylinder is inside the tray, released; the red button was pressed
order_matters: true
objects:
- name: blue_cylinder
  shape: cylinder
  size: [0.022, 0.06]
  color: blue
  description: blue cylinder
  place:
    x: [0.42, 0.55]
    y: [0.05, 0.22]
fixtures:
- name: red_button
  kind: button
  color: red
  description: red button
  place:
    x: [0.45, 0.6]
    y: [-0.22, -0.1]
    yaw: [-0.5, 0.5]
- name: tray
  kind: tray
  color: grey
  description: tray
  place:
    x: [0.58, 0.66]
    y: [-0.02, 0.12]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: blue_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue cylinder, hover over the blue cylinder]
- anchor: blue_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the blue cylinder, pick up the blue cylinder]
- anchor: blue_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the blue cylinder, raise the blue cylinder]
- anchor: tray
  point: interior
  offset: [0, 0, 0.125]
  subtask: [carry the blue cylinder above the tray, move the blue cylinder over the tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.04]
  gripper: open
  subtask: [lower the blue cylinder into the tray and release it, drop the blue cylinder in the tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the tray]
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
  all:
  - inside:
      object: blue_cylinder
      container: tray
  - pressed:
      button: red_button
