# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_orange_ring_in_tray
family: ring
heldout: false
description: Grasp the orange ring, then lower the orange ring into the tray and release it.
randomisation: tray at x 0.5 to 0.65 m, y -0.2 to 0.2 m, yaw -0.3 to 0.3 rad; orange ring at x 0.42 to 0.62 m, y -0.22 to
  0.22 m; look-alike orange cylinder, purple ring placed at random
success_condition: the orange ring is inside the tray, released
order_matters: true
objects:
- name: orange_ring
  shape: ring
  size: [0.04, 0.012]
  color: orange
  description: orange ring
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: orange_cylinder
  shape: cylinder
  size: [0.025, 0.03]
  color: orange
  description: orange cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
- name: purple_ring
  shape: ring
  size: [0.04, 0.012]
  color: purple
  description: purple ring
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
- anchor: orange_ring
  offset: [0, 0.04, 0.1]
  orient: world
  gripper: open
  subtask: [move above the orange ring, hover over the orange ring]
- anchor: orange_ring
  offset: [0, 0.04, 0.0]
  gripper: close
  subtask: [grasp the orange ring, pick up the orange ring]
- anchor: orange_ring
  offset: [0, 0.04, 0.12]
  subtask: [lift the orange ring, raise the orange ring]
- anchor: tray
  point: interior
  offset: [0, 0.04, 0.12]
  subtask: [carry the orange ring above the tray, move the orange ring over the tray]
- anchor: tray
  point: interior
  offset: [0, 0.04, 0.024]
  gripper: open
  subtask: [lower the orange ring into the tray and release it, drop the orange ring in the tray]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the tray]
success:
  inside:
    object: orange_ring
    container: tray
