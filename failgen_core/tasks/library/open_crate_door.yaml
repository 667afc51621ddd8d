# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: open_crate_door
family: door_open
heldout: false
description: Swing the crate door fully open and let go.
randomisation: crate door at x 0.62 to 0.68 m, y -0.1 to 0.06 m, yaw -0.15 to 0.15 rad
success_condition: the crate door is open beyond 0.75 rad
order_matters: false
objects: []
fixtures:
- name: crate
  kind: door
  color: brown
  description: crate door
  place:
    x: [0.62, 0.68]
    y: [-0.1, 0.06]
    yaw: [-0.15, 0.15]
keyframes:
- anchor: crate
  point: door_handle
  offset: [0, 0, 0.1]
  gripper: open
  subtask: [move the gripper above the crate door's handle, bring the open gripper over the door handle]
- anchor: crate
  point: door_handle
  offset: [0, 0, 0.01]
  gripper: close
  subtask: [grasp the crate door's handle, lower the gripper and close it on the handle]
- anchor: crate
  point: door_handle
  angle: 0.35
  offset: [0, 0, 0.01]
  rpy: [3.14159265, 0, -0.35]
  reach_tolerance_m: 0.03
  reach_why: the hand pulls the handle along chords of its arc while the door's hinge holds it on the arc; the hand ends up
    to 3 cm off the chord's end (measured)
  subtask: [start pulling the crate door open, swing the door towards the robot]
- anchor: crate
  point: door_handle
  angle: 0.7
  offset: [0, 0, 0.01]
  rpy: [3.14159265, 0, -0.7]
  reach_tolerance_m: 0.03
  reach_why: the hand pulls the handle along chords of its arc while the door's hinge holds it on the arc; the hand ends up
    to 3 cm off the chord's end (measured)
  subtask: [keep swinging the crate door open, pull the door further open]
- anchor: crate
  point: door_handle
  angle: 1.05
  offset: [0, 0, 0.01]
  rpy: [3.14159265, 0, -1.05]
  gripper: open
  reach_tolerance_m: 0.03
  reach_why: the hand pulls the handle along chords of its arc while the door's hinge holds it on the arc; the hand ends up
    to 3 cm off the chord's end (measured)
  subtask: [swing the crate door fully open and let go, open the door and release the handle]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up and away from the crate door, retreat upwards]
success:
  joint_above:
    fixture: crate
    value: 0.75
