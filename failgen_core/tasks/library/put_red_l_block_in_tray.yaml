# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_red_l_block_in_tray
family: lshape
heldout: false
description: Grasp the red L-shaped block, then lower the red L-shaped block into the white tray and release it.
randomisation: white tray at x 0.5 to 0.65 m, y -0.2 to 0.2 m, yaw -0.3 to 0.3 rad; red L-shaped block at x 0.42 to 0.62 m,
  y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; look-alike pink L-shaped block placed at random
success_condition: the red L-shaped block is inside the white tray, released
order_matters: true
objects:
- name: red_l
  shape: lshape
  size: [0.11, 0.065, 0.03, 0.03]
  color: red
  description: red L-shaped block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: pink_l
  shape: lshape
  size: [0.11, 0.065, 0.03, 0.03]
  color: pink
  description: pink L-shaped block
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
fixtures:
- name: tray
  kind: tray
  color: white
  description: white tray
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
    yaw: [-0.3, 0.3]
keyframes:
- anchor: red_l
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red L-shaped block, hover over the red L-shaped block]
- anchor: red_l
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the red L-shaped block, pick up the red L-shaped block]
- anchor: red_l
  offset: [0, 0, 0.12]
  subtask: [lift the red L-shaped block, raise the red L-shaped block]
- anchor: tray
  point: interior
  offset: [0, 0, 0.12]
  subtask: [carry the red L-shaped block above the white tray, move the red L-shaped block over the white tray]
- anchor: tray
  point: interior
  offset: [0, 0, 0.027]
  gripper: open
  subtask: [lower the red L-shaped block into the white tray and release it, drop the red L-shaped block in the white tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white tray]
success:
  inside:
    object: red_l
    container: tray
