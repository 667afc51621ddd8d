# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_bar_in_open_drawer
family: drawer_store
heldout: false
description: Grasp the blue bar, then lower the blue bar into the white drawer and release it.
randomisation: white drawer at x 0.68 to 0.72 m, y 0.1 to 0.16 m, yaw -0.1 to 0.1 rad; blue bar at x 0.42 to 0.55 m, y -0.25
  to -0.1 m, yaw 1.3 to 1.85 rad; look-alike blue cylinder placed at random
success_condition: the blue bar is inside the white drawer, released
order_matters: true
objects:
- name: blue_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: blue
  description: blue bar
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
    yaw: [1.3, 1.85]
- name: blue_cylinder
  shape: cylinder
  size: [0.02, 0.045]
  color: blue
  description: blue cylinder
  distractor: true
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.05]
fixtures:
- name: drawer
  kind: drawer
  color: white
  description: white drawer
  joint: 0.14
  place:
    x: [0.68, 0.72]
    y: [0.1, 0.16]
    yaw: [-0.1, 0.1]
keyframes:
- anchor: blue_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue bar, hover over the blue bar]
- anchor: blue_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the blue bar, pick up the blue bar]
- anchor: blue_bar
  offset: [0, 0, 0.16]
  subtask: [lift the blue bar, raise the blue bar]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.13]
  orient: world
  subtask: [carry the blue bar above the open white drawer, move the blue bar over the white drawer]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.03]
  orient: world
  gripper: open
  reach_tolerance_m: 0.08
  reach_why: the object touches down in the drawer before the grasp point reaches its target (stopped 5-6.5 cm above, measured);
    the release drops it in
  subtask: [lower the blue bar into the white drawer and release it, drop the blue bar in the white drawer]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white drawer]
success:
  inside:
    object: blue_bar
    container: drawer
