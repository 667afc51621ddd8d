name: close_drawer
family: drawer
description: Push the open drawer shut.
randomisation: cabinet position x 0.66-0.72 m, y -0.12-0.12 m, yaw +-0.15 rad; the drawer starts 14 cm open.
success_condition: the drawer is within 3 cm of closed.
fixtures:
  - name: drawer
    kind: drawer
    color: brown
    description: drawer
    joint: 0.14
    place: {x: [0.66, 0.72], y: [-0.12, 0.12], yaw: [-0.15, 0.15]}
keyframes:
  - {anchor: drawer, point: handle, offset: [-0.04, 0, 0.1], gripper: close, subtask: ["close the gripper in front of the drawer handle", "move the closed gripper before the handle"]}
  - {anchor: drawer, point: handle, offset: [-0.035, 0, 0.0], subtask: ["lower the gripper to the handle", "bring the gripper down to handle height"]}
  - {anchor: drawer, point: handle, offset: [0.125, 0, 0.0], subtask: ["push the drawer closed", "shove the drawer back in"]}
  - {anchor: gripper, offset: [-0.03, 0, 0.1], subtask: ["move the gripper away from the drawer", "retreat upwards"]}
success:
  joint_below: {fixture: drawer, value: 0.03}
