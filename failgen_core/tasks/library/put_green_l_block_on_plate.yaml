# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_green_l_block_on_plate
family: lshape
heldout: false
description: Grasp the green L-shaped block, then place the green L-shaped block on the plate and release it.
randomisation: plate at x 0.5 to 0.65 m, y -0.2 to 0.2 m; green L-shaped block at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw
  1.3 to 1.85 rad; look-alike green bar placed at random
success_condition: the green L-shaped block rests on the plate, released
order_matters: true
objects:
- name: green_l
  shape: lshape
  size: [0.11, 0.065, 0.03, 0.03]
  color: green
  description: green L-shaped block
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: green_bar
  shape: box
  size: [0.11, 0.03, 0.03]
  color: green
  description: green bar
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
fixtures:
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
keyframes:
- anchor: green_l
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green L-shaped block, hover over the green L-shaped block]
- anchor: green_l
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the green L-shaped block, pick up the green L-shaped block]
- anchor: green_l
  offset: [0, 0, 0.12]
  subtask: [lift the green L-shaped block, raise the green L-shaped block]
- anchor: plate
  point: top
  offset: [0, 0, 0.141]
  subtask: [carry the green L-shaped block above the plate, move the green L-shaped block over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.021]
  gripper: open
  subtask: [place the green L-shaped block on the plate and release it, set the green L-shaped block down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
success:
  on_top:
    object: green_l
    support: plate
