# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: golden_dial_and_mug
family: golden_new_kinds
heldout: false
description: Turn the red dial counter-clockwise to the mark and let go, then grasp the green mug, then place the green mug
  on the plate and release it.
randomisation: red dial at x 0.45 to 0.55 m, y -0.2 to -0.12 m; plate at x 0.6 to 0.65 m, y -0.05 to 0.05 m; green mug at
  x 0.45 to 0.52 m, y 0.12 to 0.2 m, yaw -0.6 to 0.6 rad; look-alike green ring placed at random
success_condition: the red dial is turned counter-clockwise past 0.7 rad; the green mug rests on the plate, released; the
  green mug stands upright
order_matters: true
objects:
- name: green_mug
  shape: mug
  size: [0.028, 0.075]
  color: green
  description: green mug
  place:
    x: [0.45, 0.52]
    y: [0.12, 0.2]
    yaw: [-0.6, 0.6]
- name: green_ring
  shape: ring
  size: [0.04, 0.012]
  color: green
  description: green ring
  distractor: true
  place:
    x: [0.42, 0.62]
    y: [-0.22, 0.22]
fixtures:
- name: dial
  kind: knob
  color: red
  description: red dial
  place:
    x: [0.45, 0.55]
    y: [-0.2, -0.12]
- name: plate
  kind: plate
  color: white
  description: plate
  place:
    x: [0.6, 0.65]
    y: [-0.05, 0.05]
keyframes:
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 0.0]
  gripper: open
  subtask: [move the gripper above the red dial, hover over the red dial]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.0]
  gripper: close
  subtask: [grasp the red dial, close the gripper on the red dial's grip]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 0.5]
  subtask: [start turning the red dial counter-clockwise, turn the red dial part of the way]
- anchor: dial
  point: grip
  rpy: [3.14159265, 0, 1.0]
  gripper: open
  subtask: [turn the red dial counter-clockwise to the mark and let go, finish turning the red dial and release it]
- anchor: dial
  point: top
  offset: [0, 0, 0.08]
  rpy: [3.14159265, 0, 1.0]
  subtask: [move the gripper up, retreat from the red dial]
- anchor: green_mug
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green mug, hover over the green mug]
- anchor: green_mug
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the green mug, pick up the green mug]
- anchor: green_mug
  offset: [0, 0, 0.12]
  subtask: [lift the green mug, raise the green mug]
- anchor: plate
  point: top
  offset: [0, 0, 0.1635]
  subtask: [carry the green mug above the plate, move the green mug over the plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.0435]
  gripper: open
  subtask: [place the green mug on the plate and release it, set the green mug down on the plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the plate]
success:
  all:
  - joint_above:
      fixture: dial
      value: 0.7
  - on_top:
      object: green_mug
      support: plate
  - upright:
      object: green_mug
