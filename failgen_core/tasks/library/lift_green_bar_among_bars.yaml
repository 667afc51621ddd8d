# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_green_bar_among_bars
family: pick_lift
heldout: false
description: Grasp the green bar.
randomisation: green bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; look-alike cyan bar, green cylinder
  placed at random
success_condition: the green bar is lifted at least 0.08 m
order_matters: false
objects:
- name: green_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: green
  description: green bar
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: cyan_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: cyan
  description: cyan bar
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
- name: green_cylinder
  shape: cylinder
  size: [0.02, 0.045]
  color: green
  description: green cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures: []
keyframes:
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
success:
  lifted:
    object: green_bar
    height_m: 0.08
