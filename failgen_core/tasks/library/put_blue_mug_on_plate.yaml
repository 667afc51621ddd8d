# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_blue_mug_on_plate
family: mug
heldout: false
description: Grasp the blue mug, then place the blue mug on the yellow plate and release it.
randomisation: yellow plate at x 0.5 to 0.65 m, y -0.2 to 0.2 m; blue mug at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw -0.8
  to 0.8 rad; look-alike white mug placed at random
success_condition: the blue mug rests on the yellow plate, released; the blue mug stands upright
order_matters: true
objects:
- name: blue_mug
  shape: mug
  size: [0.028, 0.075]
  color: blue
  description: blue mug
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [-0.8, 0.8]
- name: white_mug
  shape: mug
  size: [0.028, 0.075]
  color: white
  description: white mug
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [-0.8, 0.8]
fixtures:
- name: plate
  kind: plate
  color: yellow
  description: yellow plate
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
keyframes:
- anchor: blue_mug
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the blue mug, hover over the blue mug]
- anchor: blue_mug
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the blue mug, pick up the blue mug]
- anchor: blue_mug
  offset: [0, 0, 0.12]
  subtask: [lift the blue mug, raise the blue mug]
- anchor: plate
  point: top
  offset: [0, 0, 0.1635]
  subtask: [carry the blue mug above the yellow plate, move the blue mug over the yellow plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.0435]
  gripper: open
  subtask: [place the blue mug on the yellow plate and release it, set the blue mug down on the yellow plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the yellow plate]
success:
  all:
  - on_top:
      object: blue_mug
      support: plate
  - upright:
      object: blue_mug
