# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: stack_red_on_green
family: stack
heldout: false
description: Grasp the red block, then place the red block on the green block and release it.
randomisation: green block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to 0.5 rad; red block at x 0.42 to 0.62 m, y -0.22
  to 0.22 m, yaw -0.5 to 0.5 rad; look-alike pink block placed at random
success_condition: the red block rests on the green block, released
order_matters: true
objects:
- name: green_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: green
  description: green block
  mass: 0.3
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: red_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: red
  description: red block
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
- name: pink_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: pink
  description: pink block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: red_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red block, hover over the red block]
- anchor: red_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red block, pick up the red block]
- anchor: red_block
  offset: [0, 0, 0.12]
  subtask: [lift the red block, raise the red block]
- anchor: green_block
  point: top
  offset: [0, 0, 0.146]
  subtask: [carry the red block above the green block, move the red block over the green block]
- anchor: green_block
  point: top
  offset: [0, 0, 0.026]
  gripper: open
  subtask: [place the red block on the green block and release it, set the red block down on the green block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the green block]
success:
  on_top:
    object: red_block
    support: green_block
