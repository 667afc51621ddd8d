# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_orange_l_among_bars
family: lshape
heldout: false
description: Grasp the orange L-shaped block.
randomisation: orange L-shaped block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; look-alike orange bar, purple
  L-shaped block placed at random
success_condition: the orange L-shaped block is lifted at least 0.11 m
order_matters: false
objects:
- name: orange_l
  shape: lshape
  size: [0.12, 0.07, 0.03, 0.03]
  color: orange
  description: orange L-shaped block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: orange_bar
  shape: box
  size: [0.12, 0.03, 0.03]
  color: orange
  description: orange bar
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
- name: purple_l
  shape: lshape
  size: [0.12, 0.07, 0.03, 0.03]
  color: purple
  description: purple L-shaped block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
fixtures: []
keyframes:
- anchor: orange_l
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the orange L-shaped block, hover over the orange L-shaped block]
- anchor: orange_l
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the orange L-shaped block, pick up the orange L-shaped block]
- anchor: orange_l
  offset: [0, 0, 0.15]
  subtask: [lift the orange L-shaped block, raise the orange L-shaped block]
success:
  lifted:
    object: orange_l
    height_m: 0.11
