name: open_drawer
family: drawer
description: Grasp the drawer handle and pull the drawer open.
randomisation: cabinet position x 0.66-0.72 m, y -0.12-0.12 m, yaw +-0.15 rad.
success_condition: the drawer is pulled out at least 10 cm.
fixtures:
  - name: drawer
    kind: drawer
    color: brown
    description: drawer
    place: {x: [0.66, 0.72], y: [-0.12, 0.12], yaw: [-0.15, 0.15]}
keyframes:
  - anchor: drawer
    point: handle
    offset: [0, 0, 0.1]
    gripper: open
    subtask: ["move the gripper above the drawer handle", "bring the open gripper over the handle"]
  - anchor: drawer
    point: handle
    offset: [0, 0, 0.01]
    gripper: close
    subtask: ["grasp the drawer handle", "lower the gripper and close it on the handle"]
  - anchor: drawer
    point: handle
    offset: [-0.14, 0, 0.01]
    gripper: open
    reach_tolerance_m: 0.03
    reach_why: the drawer's joint friction holds the hand back by up to 1.5 cm while it pulls (measured); free, it converges
    subtask: ["pull the drawer open and let go of the handle", "pull the handle towards the robot and release it"]
  - anchor: gripper
    offset: [0, 0, 0.1]
    subtask: ["move the gripper up and away from the drawer", "retreat upwards"]
success:
  joint_above: {fixture: drawer, value: 0.1}
