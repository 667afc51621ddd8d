# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: clear_two_bars_into_tray
family: clear
heldout: false
description: Grasp the red bar, then lower the red bar into the tray and release it, then grasp the green bar, then lower
  the green bar into the tray and release it.
randomisation: tray at x 0.62 to 0.68 m, y -0.05 to 0.05 m, yaw -0.2 to 0.2 rad; red bar at x 0.36 to 0.5 m, y -0.22 to -0.08
  m, yaw 1.3 to 1.85 rad; green bar at x 0.36 to 0.5 m, y 0.08 to 0.22 m, yaw 1.3 to 1.85 rad
success_condition: the red bar is inside the tray, released; the green bar is inside the tray, released
order_matters: true
objects:
- name: red_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: red
  description: red bar
  place:
    x: [0.36, 0.5]
    y: [-0.22, -0.08]
    yaw: [1.3, 1.85]
- name: green_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: green
  description: green bar
  place:
    x: [0.36, 0.5]
    y: [0.08, 0.22]
    yaw: [1.3, 1.85]
fixtures:
- name: tray
  kind: tray
  color: grey
  description: tray
  place:
    x: [0.62, 0.68]
    y: [-0.05, 0.05]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: red_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red bar, hover over the red bar]
- anchor: red_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red bar, pick up the red bar]
- anchor: red_bar
  offset: [0, 0, 0.12]
  subtask: [lift the red bar, raise the red bar]
- anchor: tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the red bar above the tray, move the red bar over the tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the red bar into the tray and release it, drop the red bar in the tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the tray]
- anchor: green_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green bar, hover over the green bar]
- anchor: green_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the green bar, pick up the green bar]
- anchor: green_bar
  offset: [0, 0, 0.12]
  subtask: [lift the green bar, raise the green bar]
- anchor: tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the green bar above the tray, move the green bar over the tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the green bar into the tray and release it, drop the green bar in the tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the tray]
success:
  all:
  - inside:
      object: red_bar
      container: tray
  - inside:
      object: green_bar
      container: tray
