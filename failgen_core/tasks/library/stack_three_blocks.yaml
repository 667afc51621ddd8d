name: stack_three_blocks
family: stack
description: Build a tower - the red block on the blue block, then the green block on the red block.
randomisation: three blocks placed x 0.42-0.64 m, y -0.22-0.22 m, yaw +-0.5 rad.
success_condition: red rests on blue and green rests on red, all released.
order_matters: true
objects:
  - {name: blue_block, shape: box, size: [0.05, 0.05, 0.04], color: blue, description: blue block, mass: 0.3,
     place: {x: [0.45, 0.6], y: [-0.2, 0.2], yaw: [-0.5, 0.5]}}
  - {name: red_block, shape: box, size: [0.04, 0.04, 0.04], color: red, description: red block,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
  - {name: green_block, shape: box, size: [0.04, 0.04, 0.04], color: green, description: green block,
     place: {x: [0.42, 0.64], y: [-0.22, 0.22], yaw: [-0.5, 0.5]}}
keyframes:
  - {anchor: red_block, offset: [0, 0, 0.1], gripper: open, subtask: ["move above the red block", "hover over the red block"]}
  - {anchor: red_block, gripper: close, subtask: ["grasp the red block", "pick up the red block"]}
  - {anchor: red_block, offset: [0, 0, 0.12], subtask: ["lift the red block", "raise the red block"]}
  - {anchor: blue_block, point: top, offset: [0, 0, 0.1], subtask: ["carry the red block above the blue block", "move the red block over the blue block"]}
  - {anchor: blue_block, point: top, offset: [0, 0, 0.023], gripper: open, subtask: ["put the red block on the blue block", "stack the red block onto the blue block"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat upwards"]}
  - {anchor: green_block, offset: [0, 0, 0.1], subtask: ["move above the green block", "hover over the green block"]}
  - {anchor: green_block, gripper: close, subtask: ["grasp the green block", "pick up the green block"]}
  - {anchor: green_block, offset: [0, 0, 0.16], subtask: ["lift the green block", "raise the green block"]}
  - {anchor: red_block, point: top, offset: [0, 0, 0.1], subtask: ["carry the green block above the red block", "move the green block over the tower"]}
  - {anchor: red_block, point: top, offset: [0, 0, 0.023], gripper: open, subtask: ["put the green block on the red block", "stack the green block on top"]}
  - {anchor: gripper, offset: [0, 0, 0.1], subtask: ["move the gripper up", "retreat from the tower"]}
success:
  all:
    - on_top: {object: red_block, support: blue_block}
    - on_top: {object: green_block, support: red_block}
