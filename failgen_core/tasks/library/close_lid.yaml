name: close_lid
family: lid
description: Push the box's open lid shut.
randomisation: box x 0.5-0.6 m, y -0.15-0.15 m, yaw +-0.2 rad; the lid starts open at 1.2 rad.
success_condition: the lid is within 0.12 rad of closed.
fixtures:
  - {name: box, kind: lidbox, color: orange, description: box, joint: 1.2, place: {x: [0.5, 0.6], y: [-0.15, 0.15], yaw: [-0.2, 0.2]}}
keyframes:
  - {anchor: box, point: lid_arc, angle: 1.2, normal: 0.08, gripper: close, subtask: ["move the closed gripper behind the open lid", "go behind the lid"]}
  - {anchor: box, point: lid_arc, angle: 1.2, normal: 0.01, subtask: ["touch the back of the lid", "bring the gripper against the lid"]}
  - {anchor: box, point: lid_arc, angle: 0.7, normal: 0.005, subtask: ["push the lid down part of the way", "start closing the lid"]}
  - {anchor: box, point: lid_arc, angle: 0.25, normal: 0.015, subtask: ["push the lid shut", "close the lid completely"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the box"]}
success:
  joint_below: {fixture: box, value: 0.12}
