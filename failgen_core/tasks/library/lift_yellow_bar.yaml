# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: lift_yellow_bar
family: pick_lift
heldout: false
description: Grasp the yellow bar.
randomisation: yellow bar at x 0.42 to 0.62 m, y -0.22 to 0.22 m, yaw 1.3 to 1.85 rad; look-alike orange bar placed at random
success_condition: the yellow bar is lifted at least 0.10 m
order_matters: false
objects:
- name: yellow_bar
  shape: box
  size: [0.12, 0.035, 0.035]
  color: yellow
  description: yellow bar
  place:
    x: &id001 [0.42, 0.62]
    y: &id002 [-0.22, 0.22]
    yaw: [1.3, 1.85]
- name: orange_bar
  shape: box
  size: [0.12, 0.035, 0.035]
  color: orange
  description: orange bar
  distractor: true
  place:
    x: *id001
    y: *id002
    yaw: [1.3, 1.85]
fixtures: []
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
  offset: [0, 0, 0.14]
  subtask: [lift the yellow bar, raise the yellow bar]
success:
  lifted:
    object: yellow_bar
    height_m: 0.1
