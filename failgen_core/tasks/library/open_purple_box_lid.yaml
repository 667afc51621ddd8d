# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: open_purple_box_lid
family: lid_open
heldout: false
description: Swing the lid fully open and let go.
randomisation: purple box at x 0.45 to 0.52 m, y -0.12 to 0.12 m, yaw -0.2 to 0.2 rad
success_condition: the purple box's lid is open beyond 0.8 rad
order_matters: false
objects: []
fixtures:
- name: box
  kind: lidbox
  color: purple
  description: purple box
  place:
    x: [0.45, 0.52]
    y: [-0.12, 0.12]
    yaw: [-0.2, 0.2]
keyframes:
- anchor: box
  point: knob
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the purple box's lid handle, go over the handle of the lid]
- anchor: box
  point: knob
  rpy: &id001 [3.14159265, 0, 1.5707963]
  gripper: close
  subtask: [grasp the lid's handle, close the gripper on the lid's handle]
- anchor: box
  point: knob
  angle: 0.6
  rpy: *id001
  subtask: [start lifting the lid, swing the lid up part of the way]
- anchor: box
  point: knob
  angle: 1.05
  rpy: *id001
  gripper: open
  subtask: [swing the lid fully open and let go, open the lid and release the handle]
- anchor: box
  point: knob
  angle: 1.05
  rpy: *id001
  offset: [0.07, 0, 0.04]
  reach_tolerance_m: 0.05
  reach_why: the point 7 cm beyond the raised handle lies at the edge of the arm's reach; IK settles 2-4.5 cm short (a nearer
    retreat drags the lid shut)
  subtask: [move the gripper away from the lid, retreat from the purple box]
success:
  joint_above:
    fixture: box
    value: 0.8
