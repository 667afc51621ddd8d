# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_blue_cylinder_in_tray
family: place_in
heldout: false
description: Grasp the blue cylinder, then lower the blue cylinder into the tray and release it.
randomisation: tray at x 0.5 to 0.65 m, y -0.2 to 0.2 m, yaw -0.3 to 0.3 rad; blue cylinder at x 0.42 to 0.62 m, y -0.22 to
  0.22 m; look-alike cyan cylinder placed at random
success_condition: the blue cylinder is inside the tray, released
order_matters: true
objects:
- name: blue_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: blue
  description: blue cylinder
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: cyan_cylinder
  shape: cylinder
  size: [0.02, 0.05]
  color: cyan
  description: cyan cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures:
- name: tray
  kind: tray
  color: grey
  description: tray
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.3, 0.3]
keyframes:
- anchor: blue_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue cylinder, hover over the blue cylinder]
- anchor: blue_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the blue cylinder, pick up the blue cylinder]
- anchor: blue_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the blue cylinder, raise the blue cylinder]
- anchor: tray
  point: interior
  offset: [0, 0, 0.125]
  subtask: [carry the blue cylinder above the tray, move the blue cylinder over the tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.04]
  gripper: open
  subtask: [lower the blue cylinder into the tray and release it, drop the blue cylinder in the tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the tray]
success:
  inside:
    object: blue_cylinder
    container: tray
