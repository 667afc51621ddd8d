# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_cylinder_in_box_and_close
family: box_store
heldout: false
description: Grasp the red cylinder, then lower the red cylinder into the white box and release it, then push the lid shut.
randomisation: white box at x 0.55 to 0.62 m, y 0.05 to 0.15 m, yaw -0.15 to 0.15 rad; red cylinder at x 0.42 to 0.55 m, y
  -0.25 to -0.1 m
success_condition: the red cylinder is inside the white box, released; the white box's lid is shut (below 0.15 rad)
order_matters: true
objects:
- name: red_cylinder
  shape: cylinder
  size: [0.02, 0.045]
  color: red
  description: red cylinder
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
fixtures:
- name: box
  kind: lidbox
  color: white
  description: white box
  joint: 1.3
  place:
    x: [0.55, 0.62]
    y: [0.05, 0.15]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: red_cylinder
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the red cylinder, hover over the red cylinder]
- anchor: red_cylinder
  offset: [0, 0, 0.005]
  gripper: close
  subtask: [grasp the red cylinder, pick up the red cylinder]
- anchor: red_cylinder
  offset: [0, 0, 0.165]
  subtask: [lift the red cylinder, raise the red cylinder]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.145]
  subtask: [carry the red cylinder above the white box, move the red cylinder over the open white box]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.035]
  gripper: open
  subtask: [lower the red cylinder into the white box and release it, drop the red cylinder in the white box]
- anchor: gripper
  offset: [0, 0, 0.16]
  subtask: [move the gripper up, retreat from the white box]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.08
  offset: [0, 0, 0.1]
  gripper: close
  subtask: [close the gripper and move it over the back of the lid, go above and behind the open lid]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.08
  subtask: [lower the gripper behind the lid, descend behind the lid]
- anchor: box
  point: lid_arc
  angle: 1.3
  normal: 0.01
  subtask: [touch the back of the lid, bring the gripper against the lid]
- anchor: box
  point: lid_arc
  angle: 0.7
  normal: 0.005
  subtask: [push the lid down part of the way, start closing the lid]
- anchor: box
  point: lid_arc
  angle: 0.25
  normal: 0.015
  subtask: [push the lid shut, close the white box's lid]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the white box]
success:
  all:
  - inside:
      object: red_cylinder
      container: box
  - joint_below:
      fixture: box
      value: 0.15
