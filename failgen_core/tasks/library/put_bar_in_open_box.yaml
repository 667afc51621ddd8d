# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: put_bar_in_open_box
family: box_store
heldout: false
description: Grasp the yellow bar, then lower the yellow bar into the grey box and release it.
randomisation: grey box at x 0.55 to 0.62 m, y 0.05 to 0.15 m, yaw -0.15 to 0.15 rad; yellow bar at x 0.42 to 0.55 m, y -0.25
  to -0.1 m, yaw 1.25 to 1.55 rad
success_condition: the yellow bar is inside the grey box, released
order_matters: true
objects:
- name: yellow_bar
  shape: box
  size: [0.11, 0.035, 0.035]
  color: yellow
  description: yellow bar
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
    yaw: [1.25, 1.55]
fixtures:
- name: box
  kind: lidbox
  color: grey
  description: grey box
  joint: 1.3
  place:
    x: [0.55, 0.62]
    y: [0.05, 0.15]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: yellow_bar
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the yellow bar, hover over the yellow bar]
- anchor: yellow_bar
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the yellow bar, pick up the yellow bar]
- anchor: yellow_bar
  offset: [0, 0, 0.16]
  subtask: [lift the yellow bar, raise the yellow bar]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.14]
  subtask: [carry the yellow bar above the grey box, move the yellow bar over the open grey box]
- anchor: box
  point: interior
  offset: [-0.012, 0, 0.03]
  gripper: open
  subtask: [lower the yellow bar into the grey box and release it, drop the yellow bar in the grey box]
- anchor: gripper
  offset: [0, 0, 0.16]
  subtask: [move the gripper up, retreat from the grey box]
success:
  inside:
    object: yellow_bar
    container: box
