# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_red_block_left_of_blue_block
family: beside
heldout: true
description: Grasp the red block, then set the red block down beside the blue block and release it.
randomisation: red block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to 0.5 rad; blue block at x 0.42 to 0.62 m, y -0.22
  to 0.22 m, yaw -0.5 to 0.5 rad
success_condition: the red block rests on the table 0.05-0.13 m from the blue block
order_matters: true
objects:
- name: red_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: red
  description: red block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: blue_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: blue
  description: blue block
  mass: 0.3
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
- anchor: blue_block
  offset: [0, 0.09, 0.126]
  orient: world
  subtask: [carry the red block to the left of the blue block, move the red block next to the blue block]
- anchor: blue_block
  offset: [0, 0.09, 0.006]
  orient: world
  gripper: open
  subtask: [set the red block down beside the blue block and release it, put the red block next to the blue block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat upwards]
success:
  all:
  - near:
      object: red_block
      target: blue_block
      radius_m: 0.13
  - not:
      near:
        object: red_block
        target: blue_block
        radius_m: 0.05
  - on_table:
      object: red_block
