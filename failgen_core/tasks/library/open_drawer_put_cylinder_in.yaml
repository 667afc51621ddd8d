# composed by `failatlas tasks compose` from recipes; edit freely (it is an ordinary task file)
name: open_drawer_put_cylinder_in
family: drawer_store
heldout: false
description: Pull the drawer open and let go of the handle, then grasp the yellow cylinder, then lower the yellow cylinder
  into the drawer and release it.
randomisation: drawer at x 0.68 to 0.72 m, y 0.1 to 0.16 m, yaw -0.1 to 0.1 rad; yellow cylinder at x 0.42 to 0.55 m, y -0.25
  to -0.1 m; look-alike yellow block placed at random
success_condition: the drawer is pulled out at least 10 cm; the yellow cylinder is inside the drawer, released
order_matters: true
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.02, 0.045]
  color: yellow
  description: yellow cylinder
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.1]
- name: yellow_block
  shape: box
  size: [0.04, 0.04, 0.045]
  color: yellow
  description: yellow block
  distractor: true
  place:
    x: [0.42, 0.55]
    y: [-0.25, -0.05]
    yaw: [-0.5, 0.5]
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
  offset: [0, 0, 0.165]
  subtask: [lift the yellow cylinder, raise the yellow cylinder]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.135]
  orient: world
  subtask: [carry the yellow cylinder above the open drawer, move the yellow cylinder over the drawer]
- anchor: drawer
  point: drawer_interior
  offset: [-0.01, 0, 0.035]
  orient: world
  gripper: open
  reach_tolerance_m: 0.08
  reach_why: the object touches down in the drawer before the grasp point reaches its target (stopped 5-6.5 cm above, measured);
    the release drops it in
  subtask: [lower the yellow cylinder into the drawer and release it, drop the yellow cylinder in the drawer]
- anchor: gripper
  offset: [0, 0, 0.1]
  subtask: [move the gripper up, retreat from the drawer]
success:
  all:
  - joint_above:
      fixture: drawer
      value: 0.1
  - inside:
      object: yellow_cylinder
      container: drawer
