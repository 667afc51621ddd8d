# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: insert_red_peg_not_orange
family: peg_insert
heldout: true
description: Grasp the red peg, then insert the red peg into the white socket and release it.
randomisation: white socket at x 0.5 to 0.62 m, y -0.18 to 0.18 m, yaw -0.3 to 0.3 rad; red peg at x 0.42 to 0.62 m, y -0.22
  to 0.22 m; look-alike orange peg placed at random
success_condition: the red peg is inside the white socket, released
order_matters: true
objects:
- name: red_peg
  shape: cylinder
  size: [0.016, 0.1]
  color: red
  description: red peg
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: orange_peg
  shape: cylinder
  size: [0.016, 0.1]
  color: orange
  description: orange peg
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures:
- name: socket
  kind: socket
  color: white
  description: white socket
  place:
    x: [0.5, 0.62]
    y: [-0.18, 0.18]
    yaw: [-0.3, 0.3]
keyframes:
- anchor: red_peg
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red peg, hover over the red peg]
- anchor: red_peg
  offset: [0, 0, 0.018]
  gripper: close
  subtask: [grasp the red peg, pick up the red peg]
- anchor: red_peg
  offset: [0, 0, 0.138]
  subtask: [lift the red peg, raise the red peg]
- anchor: socket
  point: top
  offset: [0, 0, 0.128]
  subtask: [carry the red peg above the white socket, align the red peg over the white socket's hole]
- anchor: socket
  point: interior
  offset: [0, 0, 0.074]
  gripper: open
  speed_mps: 0.15
  reach_tolerance_m: 0.04
  reach_why: the peg may touch the hole's floor before the grasp point reaches its target; the release leaves it standing
    in the hole
  subtask: [insert the red peg into the white socket and release it, lower the red peg into the hole]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up, retreat from the white socket]
success:
  inside:
    object: red_peg
    container: socket
