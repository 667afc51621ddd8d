name: slide_block_to_target
family: push
description: Push the cyan block along the table onto the green target square.
randomisation: block x 0.45-0.6 m, y -0.2-0.05 m, yaw +-0.3 rad; target 13-17 cm to the block's left.
success_condition: the block's centre is within 3 cm of the target's centre.
objects:
  - {name: cyan_block, shape: box, size: [0.045, 0.045, 0.04], color: cyan, description: cyan block, friction: 0.5,
     place: {x: [0.45, 0.6], y: [-0.2, 0.05], yaw: [-0.3, 0.3]}}
fixtures:
  - {name: target, kind: marker, color: green, description: green target square,
     place: {relative_to: cyan_block, x: [-0.01, 0.01], y: [0.13, 0.17], yaw: 0.0}}
keyframes:
  - {anchor: cyan_block, offset: [0, -0.06, 0.1], gripper: close, subtask: ["move the closed gripper behind the cyan block", "close the gripper and go behind the block"]}
  - {anchor: cyan_block, offset: [0, -0.055, 0.0], subtask: ["lower the gripper next to the cyan block", "bring the gripper down beside the block"]}
  - {anchor: target, offset: [0, -0.036, 0.02], speed_mps: 0.12, subtask: ["push the cyan block onto the green target", "slide the block to the target square"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["lift the gripper away", "retreat upwards"]}
success:
  near: {object: cyan_block, target: target, radius_m: 0.03}
