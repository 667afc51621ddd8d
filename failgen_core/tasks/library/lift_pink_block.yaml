# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_pink_block
family: pick_lift
heldout: false
description: Grasp the pink block.
randomisation: pink block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to 0.5 rad; look-alike purple block placed at random
success_condition: the pink block is lifted at least 0.11 m
order_matters: false
objects:
- name: pink_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: pink
  description: pink block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: purple_block
  shape: box
  size: [0.045, 0.045, 0.045]
  color: purple
  description: purple block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: pink_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the pink block, hover over the pink block]
- anchor: pink_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the pink block, pick up the pink block]
- anchor: pink_block
  offset: [0, 0, 0.15]
  subtask: [lift the pink block, raise the pink block]
success:
  lifted:
    object: pink_block
    height_m: 0.11
