# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: stack_cylinder_on_block
family: stack
heldout: false
description: Grasp the purple cylinder, then place the purple cylinder on the white block and release it.
randomisation: white block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.5 to 0.5 rad; purple cylinder at x 0.42 to 0.62
  m, y -0.22 to 0.22 m; look-alike purple block placed at random
success_condition: the purple cylinder rests on the white block, released; the purple cylinder stands upright
order_matters: true
objects:
- name: white_block
  shape: box
  size: [0.05, 0.05, 0.04]
  color: white
  description: white block
  mass: 0.3
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.5, 0.5]
- name: purple_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: purple
  description: purple cylinder
  place:
    x: *id001
    y: *id002
- name: purple_block
  shape: box
  size: [0.04, 0.04, 0.04]
  color: purple
  description: purple block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: purple_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the purple cylinder, hover over the purple cylinder]
- anchor: purple_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the purple cylinder, pick up the purple cylinder]
- anchor: purple_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the purple cylinder, raise the purple cylinder]
- anchor: white_block
  point: top
  offset: [0, 0, 0.156]
  subtask: [carry the purple cylinder above the white block, move the purple cylinder over the white block]
- anchor: white_block
  point: top
  offset: [0, 0, 0.036]
  gripper: open
  subtask: [place the purple cylinder on the white block and release it, set the purple cylinder down on the white block]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white block]
success:
  all:
  - on_top:
      object: purple_cylinder
      support: white_block
  - upright:
      object: purple_cylinder
