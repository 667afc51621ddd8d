# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: insert_peg_into_black_socket
family: peg_insert
heldout: true
description: Grasp the yellow peg, then insert the yellow peg into the black socket and release it.
randomisation: black socket at x 0.5 to 0.62 m, y -0.18 to 0.18 m, yaw -0.3 to 0.3 rad; white socket at x 0.5 to 0.62 m, y
  -0.18 to 0.18 m, yaw -0.3 to 0.3 rad; yellow peg at x 0.42 to 0.62 m, y -0.22 to 0.22 m
success_condition: the yellow peg is inside the black socket, released
order_matters: true
objects:
- name: yellow_peg
  shape: cylinder
  size: [0.016, 0.1]
  color: yellow
  description: yellow peg
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
fixtures:
- name: black_socket
  kind: socket
  color: black
  description: black socket
  place: &id001
    x: [0.5, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.3, 0.3]
- name: white_socket
  kind: socket
  color: white
  description: white socket
  place: *id001
keyframes:
- anchor: yellow_peg
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow peg, hover over the yellow peg]
- anchor: yellow_peg
  offset: [0, 0, 0.018]
  gripper: close
  subtask: [grasp the yellow peg, pick up the yellow peg]
- anchor: yellow_peg
  offset: [0, 0, 0.138]
  subtask: [lift the yellow peg, raise the yellow peg]
- anchor: black_socket
  point: top
  offset: [0, 0, 0.128]
  subtask: [carry the yellow peg above the black socket, align the yellow peg over the black socket's hole]
- anchor: black_socket
  point: interior
  offset: [0, 0, 0.074]
  gripper: open
  speed_mps: 0.15
  reach_tolerance_m: 0.04
  reach_why: the peg may touch the hole's floor before the grasp point reaches its target; the release leaves it standing
    in the hole
  subtask: [insert the yellow peg into the black socket and release it, lower the yellow peg into the hole]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up, retreat from the black socket]
success:
  inside:
    object: yellow_peg
    container: black_socket
