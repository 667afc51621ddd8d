# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: insert_blue_peg
family: peg_insert
heldout: true
description: Grasp the blue peg, then insert the blue peg into the grey socket and release it.
randomisation: grey socket at x 0.5 to 0.62 m, y -0.18 to 0.18 m, yaw -0.3 to 0.3 rad; blue peg at x 0.42 to 0.62 m, y -0.22
  to 0.22 m
success_condition: the blue peg is inside the grey socket, released
order_matters: true
objects:
- name: blue_peg
  shape: cylinder
  size: [0.016, 0.1]
  color: blue
  description: blue peg
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
fixtures:
- name: socket
  kind: socket
  color: grey
  description: grey socket
  place:
    x: [0.5, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.3, 0.3]
keyframes:
- anchor: blue_peg
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue peg, hover over the blue peg]
- anchor: blue_peg
  offset: [0, 0, 0.018]
  gripper: close
  subtask: [grasp the blue peg, pick up the blue peg]
- anchor: blue_peg
  offset: [0, 0, 0.138]
  subtask: [lift the blue peg, raise the blue peg]
- anchor: socket
  point: top
  offset: [0, 0, 0.128]
  subtask: [carry the blue peg above the grey socket, align the blue peg over the grey socket's hole]
- anchor: socket
  point: interior
  offset: [0, 0, 0.074]
  gripper: open
  speed_mps: 0.15
  reach_tolerance_m: 0.04
  reach_why: the peg may touch the hole's floor before the grasp point reaches its target; the release leaves it standing
    in the hole
  subtask: [insert the blue peg into the grey socket and release it, lower the blue peg into the hole]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up, retreat from the grey socket]
success:
  inside:
    object: blue_peg
    container: socket
