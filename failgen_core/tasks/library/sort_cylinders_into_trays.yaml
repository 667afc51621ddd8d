# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: sort_cylinders_into_trays
family: sort
heldout: false
description: Grasp the green cylinder, then lower the green cylinder into the green tray and release it, then grasp the yellow
  cylinder, then lower the yellow cylinder into the yellow tray and release it.
randomisation: green tray at x 0.62 to 0.68 m, y 0.15 to 0.21 m, yaw -0.2 to 0.2 rad; yellow tray at x 0.62 to 0.68 m, y -0.21
  to -0.15 m, yaw -0.2 to 0.2 rad; green cylinder at x 0.36 to 0.5 m, y -0.12 to 0.12 m; yellow cylinder at x 0.36 to 0.5
  m, y -0.12 to 0.12 m
success_condition: the green cylinder is inside the green tray, released; the yellow cylinder is inside the yellow tray, released
order_matters: true
objects:
- name: green_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: green
  description: green cylinder
  place:
    x: [0.36, 0.5]
    y: [-0.12, 0.12]
- name: yellow_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: yellow
  description: yellow cylinder
  place:
    x: [0.36, 0.5]
    y: [-0.12, 0.12]
fixtures:
- name: green_tray
  kind: tray
  color: green
  description: green tray
  place:
    x: [0.62, 0.68]
    y: [0.15, 0.21]
    yaw: [-0.2, 0.2]
- name: yellow_tray
  kind: tray
  color: yellow
  description: yellow tray
  place:
    x: [0.62, 0.68]
    y: [-0.21, -0.15]
    yaw: [-0.2, 0.2]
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
- anchor: green_tray
  point: interior
  offset: [0, 0, 0.125]
  subtask: [carry the green cylinder above the green tray, move the green cylinder over the green tray]
- anchor: green_tray
  point: interior
  offset: [0, 0, 0.04]
  gripper: open
  subtask: [lower the green cylinder into the green tray and release it, drop the green cylinder in the green tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the green tray]
- anchor: yellow_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow cylinder, hover over the yellow cylinder]
- anchor: yellow_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the yellow cylinder, pick up the yellow cylinder]
- anchor: yellow_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the yellow cylinder, raise the yellow cylinder]
- anchor: yellow_tray
  point: interior
  offset: [0, 0, 0.125]
  subtask: [carry the yellow cylinder above the yellow tray, move the yellow cylinder over the yellow tray]
- anchor: yellow_tray
  point: interior
  offset: [0, 0, 0.04]
  gripper: open
  subtask: [lower the yellow cylinder into the yellow tray and release it, drop the yellow cylinder in the yellow tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the yellow tray]
success:
  all:
  - inside:
      object: green_cylinder
      container: green_tray
  - inside:
      object: yellow_cylinder
      container: yellow_tray
