# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_yellow_bar_beside_red_cylinder
family: beside
heldout: true
description: Grasp the yellow bar, then set the yellow bar down beside the red cylinder and release it.
randomisation: yellow bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; red cylinder at x 0.42 to 0.62 m, y
  -0.22 to 0.22 m
success_condition: the yellow bar rests on the table 0.07-0.15 m from the red cylinder
order_matters: true
objects:
- name: yellow_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: yellow
  description: yellow bar
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: red_cylinder
  shape: cylinder
  size: [0.022, 0.05]
  color: red
  description: red cylinder
  mass: 0.3
  place:
    x: *id001
    y: *id002
fixtures: []
keyframes:
- anchor: yellow_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow bar, hover over the yellow bar]
- anchor: yellow_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the yellow bar, pick up the yellow bar]
- anchor: yellow_bar
  offset: [0, 0, 0.12]
  subtask: [lift the yellow bar, raise the yellow bar]
- anchor: red_cylinder
  offset: [0, 0.11, 0.1185]
  orient: world
  subtask: [carry the yellow bar to the left of the red cylinder, move the yellow bar next to the red cylinder]
- anchor: red_cylinder
  offset: [0, 0.11, -0.0015]
  orient: world
  gripper: open
  subtask: [set the yellow bar down beside the red cylinder and release it, put the yellow bar next to the red cylinder]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat upwards]
success:
  all:
  - near:
      object: yellow_bar
      target: red_cylinder
      radius_m: 0.15
  - not:
      near:
        object: yellow_bar
        target: red_cylinder
        radius_m: 0.07
  - on_table:
      object: yellow_bar
