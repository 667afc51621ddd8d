# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_cylinder_right_of_bar
family: beside
heldout: true
description: Grasp the green cylinder, then set the green cylinder down beside the white bar and release it.
randomisation: green cylinder at x 0.42 to 0.62 m, y -0.22 to 0.22 m; white bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw
  1.3 to 1.85 rad; look-alike green block placed at random
success_condition: the green cylinder rests on the table 0.06-0.14 m from the white bar
order_matters: true
objects:
- name: green_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: green
  description: green cylinder
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: white_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: white
  description: white bar
  mass: 0.3
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
- name: green_block
  shape: box
  size: [0.04, 0.04, 0.05]
  color: green
  description: green block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.5, 0.5]
fixtures: []
keyframes:
- anchor: green_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green cylinder, hover over the green cylinder]
- anchor: green_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the green cylinder, pick up the green cylinder]
- anchor: green_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the green cylinder, raise the green cylinder]
- anchor: white_bar
  offset: [0, -0.1, 0.1385]
  orient: world
  subtask: [carry the green cylinder to the right of the white bar, move the green cylinder next to the white bar]
- anchor: white_bar
  offset: [0, -0.1, 0.0185]
  orient: world
  gripper: open
  subtask: [set the green cylinder down beside the white bar and release it, put the green cylinder next to the white bar]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat upwards]
success:
  all:
  - near:
      object: green_cylinder
      target: white_bar
      radius_m: 0.14
  - not:
      near:
        object: green_cylinder
        target: white_bar
        radius_m: 0.06
  - on_table:
      object: green_cylinder
