# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_red_mug
family: mug
heldout: false
description: Grasp the red mug.
randomisation: red mug at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.8 to 0.8 rad; look-alike blue mug, red cylinder placed
  at random
success_condition: the red mug is lifted at least 0.10 m
order_matters: false
objects:
- name: red_mug
  shape: mug
  size: [0.03, 0.08]
  color: red
  description: red mug
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.8, 0.8]
- name: blue_mug
  shape: mug
  size: [0.03, 0.08]
  color: blue
  description: blue mug
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.8, 0.8]
- name: red_cylinder
  shape: cylinder
  size: [0.03, 0.08]
  color: red
  description: red cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures: []
keyframes:
- anchor: red_mug
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red mug, hover over the red mug]
- anchor: red_mug
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red mug, pick up the red mug]
- anchor: red_mug
  offset: [0, 0, 0.14]
  subtask: [lift the red mug, raise the red mug]
success:
  lifted:
    object: red_mug
    height_m: 0.1
