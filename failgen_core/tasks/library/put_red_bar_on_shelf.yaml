# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_red_bar_on_shelf
family: shelf
heldout: true
description: Grasp the red bar, then place the red bar on the shelf and release it.
randomisation: shelf at x 0.58 to 0.64 m, y -0.15 to 0.15 m, yaw -0.2 to 0.2 rad; red bar at x 0.4 to 0.5 m, y -0.22 to 0.22
  m, yaw 1.3 to 1.85 rad
success_condition: the red bar rests on the shelf, released
order_matters: true
objects:
- name: red_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: red
  description: red bar
  place:
    x: [0.4, 0.5]
    y: [-0.22, 0.22]
    yaw: [1.3, 1.85]
fixtures:
- name: shelf
  kind: shelf
  color: wood
  description: shelf
  place:
    x: [0.58, 0.64]
    y: [-0.15, 0.15]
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
  offset: [0, 0, 0.16]
  subtask: [lift the red bar, raise the red bar]
- anchor: shelf
  point: top
  offset: [0, 0, 0.1435]
  subtask: [carry the red bar above the shelf, move the red bar over the shelf]
- anchor: shelf
  point: top
  offset: [0, 0, 0.0235]
  gripper: open
  subtask: [place the red bar on the shelf and release it, set the red bar down on the shelf]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the shelf]
success:
  on_top:
    object: red_bar
    support: shelf
