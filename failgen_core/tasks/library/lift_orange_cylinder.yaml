# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_orange_cylinder
family: pick_lift
heldout: false
description: Grasp the orange cylinder.
randomisation: orange cylinder at x 0.42 to 0.62 m, y -0.22 to 0.22 m; look-alike orange block placed at random
success_condition: the orange cylinder is lifted at least 0.08 m
order_matters: false
objects:
- name: orange_cylinder
  shape: cylinder
  size: [0.022, 0.06]
  color: orange
  description: orange cylinder
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: orange_block
  shape: box
  size: [0.04, 0.04, 0.06]
  color: orange
  description: orange block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: orange_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the orange cylinder, hover over the orange cylinder]
- anchor: orange_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the orange cylinder, pick up the orange cylinder]
- anchor: orange_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the orange cylinder, raise the orange cylinder]
success:
  lifted:
    object: orange_cylinder
    height_m: 0.08
