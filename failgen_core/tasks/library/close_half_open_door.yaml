# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: close_half_open_door
family: door_close
heldout: false
description: Push the green crate door shut.
randomisation: green crate door at x 0.62 to 0.68 m, y -0.1 to 0.06 m, yaw -0.15 to 0.15 rad
success_condition: the green crate door is shut (below 0.15 rad)
order_matters: false
objects: []
fixtures:
- name: crate
  kind: door
  color: green
  description: green crate door
  joint: 0.8
  place:
    x: [0.62, 0.68]
    y: [-0.1, 0.06]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: crate
  point: door_arc
  angle: 0.8
  normal: 0.07
  offset: [0, 0, 0.1]
  rpy: &id001 [3.14159265, 0, -0.8]
  gripper: close
  subtask: [close the gripper and move it in front of the open green crate door, go over the front of the open door]
- anchor: crate
  point: door_arc
  angle: 0.8
  normal: 0.07
  offset: [0, 0, -0.035]
  rpy: *id001
  subtask: [lower the gripper in front of the green crate door, descend next to the door's face]
- anchor: crate
  point: door_arc
  angle: 0.8
  normal: 0.012
  offset: [0, 0, -0.035]
  rpy: *id001
  subtask: [touch the front of the green crate door, bring the gripper against the door]
- anchor: crate
  point: door_arc
  angle: 0.4
  normal: 0.008
  offset: [0, 0, -0.035]
  rpy: [3.14159265, 0, -0.4]
  reach_tolerance_m: 0.03
  reach_tolerance_deg: 10
  reach_why: the pushed door swings on ahead of the fingers, which then move on without touching it; the hand's housing stays
    against the door, which turns it up to 6 degrees from its target orientation (measured)
  subtask: [push the green crate door part of the way shut, start closing the door]
- anchor: crate
  point: door_arc
  angle: 0.0
  normal: 0.008
  offset: [0, 0, -0.035]
  reach_tolerance_m: 0.12
  reach_tolerance_deg: 40
  reach_why: the hand's housing meets the shut door's top edge while the fingers are still 7-11 cm short of their target just
    off the door's face (measured); the door is shut by then, and pressed against that edge the hand ends 23-34 degrees from
    its target orientation (measured)
  subtask: [push the green crate door shut, close the green crate door]
- anchor: gripper
  offset: [-0.03, 0, 0.1]
  subtask: [move the gripper up, retreat from the green crate door]
success:
  joint_below:
    fixture: crate
    value: 0.15
