# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_cyan_bar_in_green_tray
family: place_in
heldout: false
description: Grasp the cyan bar, then lower the cyan bar into the green tray and release it.
randomisation: green tray at x 0.5 to 0.65 m, y -0.2 to 0.2 m, yaw -0.3 to 0.3 rad; blue tray at x 0.5 to 0.65 m, y -0.2 to
  0.2 m, yaw -0.3 to 0.3 rad; cyan bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad
success_condition: the cyan bar is inside the green tray, released
order_matters: true
objects:
- name: cyan_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: cyan
  description: cyan bar
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
    yaw: [1.3, 1.85]
fixtures:
- name: green_tray
  kind: tray
  color: green
  description: green tray
  place: &id001
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.3, 0.3]
- name: blue_tray
  kind: tray
  color: blue
  description: blue tray
  place: *id001
keyframes:
- anchor: cyan_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the cyan bar, hover over the cyan bar]
- anchor: cyan_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the cyan bar, pick up the cyan bar]
- anchor: cyan_bar
  offset: [0, 0, 0.12]
  subtask: [lift the cyan bar, raise the cyan bar]
- anchor: green_tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the cyan bar above the green tray, move the cyan bar over the green tray]
- anchor: green_tray
  point: interior
  offset: [0, 0, 0.035]
  gripper: open
  subtask: [lower the cyan bar into the green tray and release it, drop the cyan bar in the green tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the green tray]
success:
  inside:
    object: cyan_bar
    container: green_tray
