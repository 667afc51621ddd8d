# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_yellow_cylinder_on_black_plate
family: place_on
heldout: false
description: Grasp the yellow cylinder, then place the yellow cylinder on the black plate and release it.
randomisation: black plate at x 0.5 to 0.65 m, y -0.2 to 0.2 m; yellow cylinder at x 0.42 to 0.62 m, y -0.22 to 0.22 m; look-alike
  orange cylinder placed at random
success_condition: the yellow cylinder rests on the black plate, released; the yellow cylinder stands upright
order_matters: true
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.022, 0.06]
  color: yellow
  description: yellow cylinder
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
- name: orange_cylinder
  shape: cylinder
  size: [0.022, 0.06]
  color: orange
  description: orange cylinder
  distractor: true
  place:
    x: *id001
    y: *id002
fixtures:
- name: plate
  kind: plate
  color: black
  description: black plate
  place:
    x: [0.5, 0.65]
    y: [-0.2, 0.2]
keyframes:
- anchor: yellow_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow cylinder, hover over the yellow cylinder]
- anchor: yellow_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the yellow cylinder, pick up the yellow cylinder]
- anchor: yellow_cylinder
  offset: [0, 0, 0.125]
  subtask: [lift the yellow cylinder, raise the yellow cylinder]
- anchor: plate
  point: top
  offset: [0, 0, 0.161]
  subtask: [carry the yellow cylinder above the black plate, move the yellow cylinder over the black plate]
- anchor: plate
  point: top
  offset: [0, 0, 0.041]
  gripper: open
  subtask: [place the yellow cylinder on the black plate and release it, set the yellow cylinder down on the black plate]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the black plate]
success:
  all:
  - on_top:
      object: yellow_cylinder
      support: plate
  - upright:
      object: yellow_cylinder
