# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_blue_cylinder_on_shelf
family: shelf
heldout: true
description: Grasp the blue cylinder, then place the blue cylinder on the white shelf and release it.
randomisation: white shelf at x 0.58 to 0.64 m, y -0.15 to 0.15 m, yaw -0.2 to 0.2 rad; blue cylinder at x 0.4 to 0.5 m, y
  -0.22 to 0.22 m; look-alike blue block placed at random
success_condition: the blue cylinder rests on the white shelf, released; the blue cylinder stands upright
order_matters: true
objects:
- name: blue_cylinder
  shape: cylinder
  size: [0.022, 0.06]
  color: blue
  description: blue cylinder
  place:
    x: [0.4, 0.5]
    y: [-0.22, 0.22]
- name: blue_block
  shape: box
  size: [0.04, 0.04, 0.06]
  color: blue
  description: blue block
  distractor: true
  place:
    x: [0.4, 0.5]
    y: [-0.22, 0.22]
    yaw: [-0.5, 0.5]
fixtures:
- name: shelf
  kind: shelf
  color: white
  description: white shelf
  place:
    x: [0.58, 0.64]
    y: [-0.15, 0.15]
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
  offset: [0, 0, 0.165]
  subtask: [lift the blue cylinder, raise the blue cylinder]
- anchor: shelf
  point: top
  offset: [0, 0, 0.161]
  subtask: [carry the blue cylinder above the white shelf, move the blue cylinder over the white shelf]
- anchor: shelf
  point: top
  offset: [0, 0, 0.041]
  gripper: open
  subtask: [place the blue cylinder on the white shelf and release it, set the blue cylinder down on the white shelf]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white shelf]
success:
  all:
  - on_top:
      object: blue_cylinder
      support: shelf
  - upright:
      object: blue_cylinder
