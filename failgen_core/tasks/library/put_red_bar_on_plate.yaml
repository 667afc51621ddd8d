# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_red_bar_on_plate
family: place_on
heldout: false
description: Grasp the red bar, then place the red bar on the plate and release it.
randomisation: plate at x 0.5 to 0.65 m, y -0.2 to 0.2 m; red bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85
  rad; look-alike red cylinder placed at random
success_condition: the red bar rests on the plate, released
order_matters: true
objects:
- name: red_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: red
  description: red bar
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: red_cylinder
  shape: cylinder
  size: [0.02, 0.045]
  color: red
  description: red cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures:
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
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
- anchor: plate
  point: top
  offset: [0, 0, 0.1435]
  subtask: [carry the red bar above the plate, move the red bar over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.0235]
  gripper: open
  subtask: [place the red bar on the plate and release it, set the red bar down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
success:
  on_top:
    object: red_bar
    support: plate
