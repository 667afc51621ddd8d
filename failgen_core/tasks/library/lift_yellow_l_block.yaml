# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_yellow_l_block
family: lshape
heldout: false
description: Grasp the yellow L-shaped block.
randomisation: yellow L-shaped block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; look-alike cyan L-shaped
  block, yellow bar placed at random
success_condition: the yellow L-shaped block is lifted at least 0.08 m
order_matters: false
objects:
- name: yellow_l
  shape: lshape
  size: [0.12, 0.07, 0.03, 0.03]
  color: yellow
  description: yellow L-shaped block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: cyan_l
  shape: lshape
  size: [0.12, 0.07, 0.03, 0.03]
  color: cyan
  description: cyan L-shaped block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
- name: yellow_bar
  shape: box
  size: [0.12, 0.03, 0.03]
  color: yellow
  description: yellow bar
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
fixtures: []
keyframes:
- anchor: yellow_l
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow L-shaped block, hover over the yellow L-shaped block]
- anchor: yellow_l
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the yellow L-shaped block, pick up the yellow L-shaped block]
- anchor: yellow_l
  offset: [0, 0, 0.12]
  subtask: [lift the yellow L-shaped block, raise the yellow L-shaped block]
success:
  lifted:
    object: yellow_l
    height_m: 0.08
