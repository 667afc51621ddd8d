# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_green_ring
family: ring
heldout: false
description: Grasp the green ring.
randomisation: green ring at x 0.42 to 0.62 m, y -0.22 to 0.22 m; look-alike yellow ring placed at random
success_condition: the green ring is lifted at least 0.08 m
order_matters: false
objects:
- name: green_ring
  shape: ring
  size: [0.04, 0.012]
  color: green
  description: green ring
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: yellow_ring
  shape: ring
  size: [0.04, 0.012]
  color: yellow
  description: yellow ring
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures: []
keyframes:
- anchor: green_ring
  offset: [0, 0.04, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green ring, hover over the green ring]
- anchor: green_ring
  offset: [0, 0.04, 0.0]
  gripper: close
  subtask: [grasp the green ring, pick up the green ring]
- anchor: green_ring
  offset: [0, 0.04, 0.12]
  subtask: [lift the green ring, raise the green ring]
success:
  lifted:
    object: green_ring
    height_m: 0.08
