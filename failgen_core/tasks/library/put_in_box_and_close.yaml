name: put_in_box_and_close
family: lid
description: Put the green bar into the open box, then close the box's lid.
randomisation: box x 0.55-0.62 m, y 0.05-0.15 m, yaw +-0.15 rad, lid open at 1.3 rad; the bar on the right, yaw 1.25-1.55 rad.
success_condition: the green bar is inside the box and the lid is closed.
order_matters: true
objects:
  - {name: green_bar, shape: box, size: [0.11, 0.035, 0.035], color: green, description: green bar,
     place: {x: [0.42, 0.55], y: [-0.25, -0.1], yaw: [1.25, 1.55]}}
fixtures:
  - {name: box, kind: lidbox, color: orange, description: box, joint: 1.3, place: {x: [0.55, 0.62], y: [0.05, 0.15], yaw: [-0.15, 0.15]}}
keyframes:
  - {anchor: green_bar, offset: [0, 0, 0.1], orient: world, gripper: open, subtask: ["move above the green bar", "hover over the green bar"]}
  - {anchor: green_bar, gripper: close, subtask: ["grasp the green bar", "pick up the green bar"]}
  - {anchor: green_bar, offset: [0, 0, 0.16], subtask: ["lift the green bar", "raise the green bar"]}
  - {anchor: box, point: interior, offset: [-0.012, 0, 0.14], subtask: ["carry the bar above the box", "move the green bar over the open box"]}
  - {anchor: box, point: interior, offset: [-0.012, 0, 0.03], gripper: open, subtask: ["lower the bar into the box and release it", "drop the green bar in the box"]}
  - {anchor: gripper, offset: [0, 0, 0.16], subtask: ["move the gripper up out of the box", "retreat upwards"]}
  - {anchor: box, point: lid_arc, angle: 1.3, normal: 0.08, offset: [0, 0, 0.1], gripper: close, subtask: ["close the gripper and move it over the back of the lid", "go above and behind the open lid"]}
  - {anchor: box, point: lid_arc, angle: 1.3, normal: 0.08, subtask: ["lower the gripper behind the lid", "descend behind the lid"]}
  - {anchor: box, point: lid_arc, angle: 1.3, normal: 0.01, subtask: ["touch the back of the lid", "bring the gripper against the lid"]}
  - {anchor: box, point: lid_arc, angle: 0.7, normal: 0.005, subtask: ["push the lid down part of the way", "start closing the lid"]}
  - {anchor: box, point: lid_arc, angle: 0.25, normal: 0.015, subtask: ["push the lid shut", "close the lid"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the box"]}
success:
  all:
    - inside: {object: green_bar, container: box}
    - joint_below: {fixture: box, value: 0.15}
