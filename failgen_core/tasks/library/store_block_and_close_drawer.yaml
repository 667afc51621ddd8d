# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: store_block_and_close_drawer
family: drawer_store
heldout: false
description: Pull the drawer open and let go of the handle, then grasp the green block, then lower the green block into the
  drawer and release it, then push the drawer closed.
randomisation: drawer at x 0.68 to 0.72 m, y 0.1 to 0.16 m, yaw -0.1 to 0.1 rad; green block at x 0.42 to 0.55 m, y -0.25
  to -0.1 m, yaw -0.4 to 0.4 rad
success_condition: the green block is inside the drawer, released; the drawer is pushed in to within 3 cm of closed
order_matters: true
objects:
- name: green_block
  shape: box
  size: [0.04, 0.04, 0.035]
  color: green
  description: green block
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
    yaw: [-0.4, 0.4]
fixtures:
- name: drawer
  kind: drawer
  color: brown
  description: drawer
  place:
    x: [0.68, 0.72]
    y: [0.1, 0.16]
    yaw: [-0.1, 0.1]
keyframes:
- anchor: drawer
  point: handle
  offset: [0, 0, 0.1]
  gripper: open
  subtask: [move the gripper above the drawer handle, bring the open gripper over the handle]
- anchor: drawer
  point: handle
  offset: [0, 0, 0.01]
  gripper: close
  subtask: [grasp the drawer handle, lower the gripper and close it on the handle]
- anchor: drawer
  point: handle
  offset: [-0.14, 0, 0.01]
  gripper: open
  reach_tolerance_m: 0.03
  reach_why: the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured)
  subtask: [pull the drawer open and let go of the handle, pull the handle towards the robot and release it]
- anchor: gripper
  offset: [0, 0, 0.12]
  subtask: [move the gripper up and away from the drawer, retreat upwards]
- anchor: green_block
  offset: [0, 0, 0.1]
  orient: world
  gripper: open
  subtask: [move above the green block, hover over the green block]
- anchor: green_block
  offset: [0, 0, 0.0]
  gripper: close
  subtask: [grasp the green block, pick up the green block]
- anchor: green_block
  offset: [0, 0, 0.16]
  subtask: [lift the green block, raise the green block]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.13]
  orient: world
  subtask: [carry the green block above the open drawer, move the green block over the drawer]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.03]
  orient: world
  gripper: open
  reach_tolerance_m: 0.08
  reach_why: the object touches down in the drawer before the grasp point reaches its target (stopped 5-6.5 cm above, measured);
    the release drops it in
  subtask: [lower the green block into the drawer and release it, drop the green block in the drawer]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the drawer]
- anchor: drawer
  point: handle
  offset: [-0.04, 0, 0.1]
  gripper: close
  subtask: [close the gripper in front of the drawer handle, move the closed gripper before the handle]
- anchor: drawer
  point: handle
  offset: [-0.035, 0, 0.0]
  subtask: [lower the gripper to the handle, bring the gripper down to handle height]
- anchor: drawer
  point: handle
  offset: [0.125, 0, 0.0]
  subtask: [push the drawer closed, shove the drawer back in]
- anchor: gripper
  offset: [-0.03, 0, 0.1]
  subtask: [move the gripper away from the drawer, retreat upwards]
success:
  all:
  - inside:
      object: green_block
      container: drawer
  - joint_below:
      fixture: drawer
      value: 0.03
